`timescale 1ns / 1ps
`default_nettype none
// f9_fig2_ii2: formula (9) on Fig. 2's 5 multipliers, modulo-scheduled and pipelined, 1 vector per 2 cycles.

`include "tanspace_spec.vh"
`include "ts_lat.vh"
`include "ts_core.vh"

// Same arithmetic as f9_fig2 (bit-exact with model/f9_fixed.py), same 5 multipliers,
// two slots per vector (ceil(8 products / 5 multipliers) = 2, the bound). Every
// multiplier is a registered block (ts_mul), so each product arrives LAT_MUL cycles after
// its operands; vectors overlap, one entering every 2 cycles. Three multipliers have
// a 2-input operand multiplexer in front (MX1/MX2 of Fig. 2, generalised), selected by
// the slot; MUL4 and MUL5 idle in odd slots. A vector's levels count clock edges from
// its operand load (level 0, an even slot). Its products take these slots:
//
//   slot | MUL1           | MUL2              | MUL3              | MUL4  | MUL5
//   -----+----------------+-------------------+-------------------+-------+------
//   even | Ax*Nx (lvl 0)  | Ay*Ny (lvl 0)     | Az*Nz (lvl 0)     | Ax*Nz | Az*Nx
//   odd  | A_N*Ny (L_P6)  | dx*A_R' (L_DY)    | dy*A_R' (L_DY)    |   -   |   -
//
// L_P6 and L_DY are odd, so each multiplier serves one vector per slot: the vector at
// level 0 in even slots, those at L_P6 and L_DY (others) in odd slots. All five
// blocks multiply signed operands: A_R, unsigned, is split as A_R' = its low
// ROM_WORD_BITS-1 bits (a signed multiplier operand as it is) and, when its top bit is
// set, dx (or dy) 2^(ROM_WORD_BITS-1) added after the product (ts_add).
//
//   value                                   | ready at level
//   ----------------------------------------+-------------------------------------------------
//   the five first-level products           | LAT_MUL
//   A_R (|Ny|, its clamp, the ROM)          | 3 + LAT_ROM
//   Ax*Nx + Ay*Ny, dx = Ax*Nz - Az*Nx       | LAT_MUL + LAT_ADD
//   dot = A.N; dx rounded                   | LAT_MUL + 2 LAT_ADD; LAT_MUL + LAT_ADD + LAT_NRW
//   A_N, A'z rounded                        | L_AN = LAT_MUL + 2 LAT_ADD + LAT_NRW
//   A_N * Ny (MUL1, odd slot)               | L_P6 + LAT_MUL, L_P6 = L_AN rounded up to odd
//   dy = Ay 2^FM - A_N Ny, rounded          | L_DY = L_P6 + LAT_MUL + LAT_ADD + LAT_NRW (odd)
//   dx*A_R', dy*A_R' (MUL2, MUL3, odd slot) | L_DY + LAT_MUL
//   plus the top bit's term                 | L_DY + LAT_MUL + LAT_ADD
//   A'x, A'y rounded: the result            | L_DY + LAT_MUL + LAT_ADD + LAT_NRW
//
// LAT_MUL = `TS_MUL_LAT, LAT_ROM = `TS_ROM_LAT, LAT_NRW = `TS_NARROW_LAT, LAT_ADD = `TS_ADD_LAT.
// Ports (ts_core.vh): in {Nz, Ny, Nx, Az, Ay, Ax}, out {A'z, A'y, A'x}.
module f9_fig2_ii2 #(
    // W: bits per input/output component, sQ1.(W-2)
    parameter integer W = `TS_W,
    // G: guard fraction bits of the intermediates A_N, dx, dy
    parameter integer G = `TS_G,
    // R: the A_R PROM's address bits (2**R entries over |Ny| in [0, 1))
    parameter integer ROM_ADDR_BITS = `TS_ROM_ADDR_BITS,
    // the A_R word, unsigned uQ(ROM_INT_BITS).(ROM_WORD_BITS - ROM_INT_BITS): its width
    parameter integer ROM_WORD_BITS = `TS_ROM_WORD_BITS,
    // and its integer bits
    parameter integer ROM_INT_BITS = `TS_ROM_INT_BITS,
    // the PROM's image file, made by make from model/spec.py
    parameter ROM_FILE = `TS_ROM_FILE,
    // the same image as one vector, for ECP5 synthesis only (ts_rom.v)
    parameter [(1 << ROM_ADDR_BITS) * ROM_WORD_BITS - 1:0] ROM_INIT = 0,
    // sideband bits carried with each vector, unchanged (ts_shell.v; ts_axis.v's tuser, tlast, tid, tdest); 0: none
    parameter integer SIDE_W = 0
) (
    `TS_CORE_PORTS(6 * W)
);
    localparam integer WM = W + G;  // A_N, dx, dy: sQ1.(W-2+G)
    localparam integer FR = ROM_WORD_BITS - ROM_INT_BITS;  // A_R's fraction bits
    localparam integer PW = 2 * W;  // a first-level product, sQ3.(2W-4)
    localparam integer ARL_W = ROM_WORD_BITS - 1;  // A_R': the low bits, zero-extended to a signed operand
    localparam integer MA_W = WM;  // MUL1-MUL3 operand a: Ax/Ay/Az or A_N/dx/dy
    localparam integer MB_W = (ARL_W + 1 > W) ? ARL_W + 1 : W;  // operand b: Nx/Ny/Nz or A_R'
    localparam integer MP_W = MA_W + MB_W;
    localparam integer P7_W = WM + ROM_WORD_BITS;  // dx * A_R, signed
    `TS_F9_LATENCIES((MA_W > MB_W) ? MA_W : MB_W);
    localparam integer L_AR = 3 + LAT_ROM;
    localparam integer L_DX = LAT_MUL + LAT_ADD + LAT_NRW;
    localparam integer L_AN = LAT_MUL + 2 * LAT_ADD + LAT_NRW;
    localparam integer L_P6 = L_AN | 1;  // the next odd slot
    localparam integer L_DY = L_P6 + LAT_MUL + LAT_ADD + LAT_NRW;
    localparam integer L_P7 = L_DY + LAT_MUL;
    localparam integer L_RES = L_P7 + LAT_ADD + LAT_NRW;

    // the formats it takes: tanspace/registry.py, through the generated include
    ts_formats #(.CORE("f9_fig2_ii2"), .W(W), .G(G), .ROM_WORD_BITS(ROM_WORD_BITS), .ROM_INT_BITS(ROM_INT_BITS), `TS_LIMITS_F9_FIG2_II2) u_formats ();

    generate
        if (L_DY % 2 != 1) begin : g_bad_schedule
            initial $fatal(1, "f9_fig2_ii2: L_DY=%0d is even: the A_R products would collide with the first-level ones", L_DY);
        end
    endgenerate

    wire en = 1'b1;  // the datapath never stalls (ts_shell.v: credit and output FIFO)
    // Waiver: two cycles per vector: only the phase's low bit tells them apart.
    /* verilator lint_off UNUSEDSIGNAL */
    `TS_CORE_SHELL(6 * W, L_RES + 1, 2);
    /* verilator lint_on UNUSEDSIGNAL */

    wire odd = phase[0];  // the slot: levels of every vector have the slot's parity
    `TS_F9_OPERANDS;

    // ---- PROM: A_R at L_AR ---------------------------------------------------------------------------
    wire [ROM_WORD_BITS-1:0] ar;
    f9_ar_prom #(
        .W(W), .ROM_ADDR_BITS(ROM_ADDR_BITS), .ROM_WORD_BITS(ROM_WORD_BITS), .ROM_FILE(ROM_FILE), .ROM_INIT(ROM_INIT)
    ) u_ar (.clk(clk), .en(en), .ny(ny), .ar(ar));

    // ---- values waiting for their odd slot ------------------------------------------------------------
    wire signed [WM-1:0] an, dx, dy, dx_dy;
    wire signed [W-1:0] ny_p6, ay_dy, az_out, az_res;
    wire [ROM_WORD_BITS-1:0] ar_dy;
    wire signed [WM-1:0] an_p6;  // A_N held one cycle into the odd slot when L_AN is even
    ts_delay #(.DATA_W(WM), .DEPTH(L_P6 - L_AN)) u_an_p6 (.clk(clk), .en(en), .din(an), .dout(an_p6));
    ts_delay #(.DATA_W(W), .DEPTH(L_P6)) u_ny_p6 (.clk(clk), .en(en), .din(ny), .dout(ny_p6));
    ts_delay #(.DATA_W(W), .DEPTH(L_P6 + LAT_MUL)) u_ay_dy (.clk(clk), .en(en), .din(ay), .dout(ay_dy));
    ts_delay #(.DATA_W(WM), .DEPTH(L_DY - L_DX)) u_dx_dy (.clk(clk), .en(en), .din(dx), .dout(dx_dy));
    ts_delay #(.DATA_W(ROM_WORD_BITS), .DEPTH(L_DY - L_AR)) u_ar_dy (.clk(clk), .en(en), .din(ar), .dout(ar_dy));

    // ---- the five multipliers, three behind a slot multiplexer --------------------------------------------
    wire [ARL_W-1:0] arl = ar_dy[ARL_W-1:0];
    reg signed [MA_W-1:0] m1_a, m2_a, m3_a;
    reg signed [MB_W-1:0] m1_b, m2_b, m3_b;
    always @(*) begin
        m1_a = odd ? an_p6 : {{(MA_W - W) {ax[W-1]}}, ax};
        m1_b = odd ? {{(MB_W - W) {ny_p6[W-1]}}, ny_p6} : {{(MB_W - W) {nx[W-1]}}, nx};
        m2_a = odd ? dx_dy : {{(MA_W - W) {ay[W-1]}}, ay};
        m2_b = odd ? {{(MB_W - ARL_W) {1'b0}}, arl} : {{(MB_W - W) {ny[W-1]}}, ny};
        m3_a = odd ? dy : {{(MA_W - W) {az[W-1]}}, az};
        m3_b = odd ? {{(MB_W - ARL_W) {1'b0}}, arl} : {{(MB_W - W) {nz[W-1]}}, nz};
    end

    // Waiver: MUL1's products (Ax*Nx, A_N*Ny) never need its top bits.
    /* verilator lint_off UNUSEDSIGNAL */
    wire signed [MP_W-1:0] mul1;
    /* verilator lint_on UNUSEDSIGNAL */
    wire signed [MP_W-1:0] mul2, mul3;
    wire signed [PW-1:0] mul4, mul5;
    ts_mulw #(.A_W(MA_W), .B_W(MB_W), .LAT(LAT_MUL)) u_mul1 (.clk(clk), .en(en), .a(m1_a), .b(m1_b), .p(mul1));
    ts_mulw #(.A_W(MA_W), .B_W(MB_W), .LAT(LAT_MUL)) u_mul2 (.clk(clk), .en(en), .a(m2_a), .b(m2_b), .p(mul2));
    ts_mulw #(.A_W(MA_W), .B_W(MB_W), .LAT(LAT_MUL)) u_mul3 (.clk(clk), .en(en), .a(m3_a), .b(m3_b), .p(mul3));
    ts_mulw #(.A_W(W), .B_W(W), .LAT(LAT_MUL)) u_mul4 (.clk(clk), .en(en), .a(ax), .b(nz), .p(mul4));
    ts_mulw #(.A_W(W), .B_W(W), .LAT(LAT_MUL)) u_mul5 (.clk(clk), .en(en), .a(az), .b(nx), .p(mul5));

    // ---- even-slot products: SUM1 (A.N), SUB1 (dx), then rounded -------------------------------------------
    wire signed [PW-1:0] p1 = mul1[PW-1:0];  // Ax*Nx, Ay*Ny, Az*Nz fit PW bits
    wire signed [PW-1:0] p2 = mul2[PW-1:0];
    wire signed [PW-1:0] p3 = mul3[PW-1:0];
    f9_sums #(.W(W), .G(G)) u_sums (
        .clk(clk), .en(en), .ax_nx(p1), .ay_ny(p2), .az_nz(p3), .ax_nz(mul4), .az_nx(mul5), .an(an), .az(az_out), .dx(dx)
    );

    // ---- odd slot of MUL1: dy = Ay 2^FM - A_N Ny, rounded (f9_dy) --------------------------------------------
    localparam integer P6_W = WM + W;
    wire signed [P6_W-1:0] p6 = mul1[P6_W-1:0];
    f9_dy #(.W(W), .G(G)) u_dy (.clk(clk), .en(en), .ay(ay_dy), .an_ny(p6), .dy(dy));

    // ---- odd slots of MUL2, MUL3: (dx, dy) * A_R, the top bit's term added, rounded ---------------------------
    wire signed [WM-1:0] dx_p7, dy_p7;
    wire ar_top_p7;
    ts_delay #(.DATA_W(2 * WM + 1), .DEPTH(LAT_MUL)) u_p7 (
        .clk (clk),
        .en  (en),
        .din ({ar_dy[ROM_WORD_BITS-1], dy, dx_dy}),
        .dout({ar_top_p7, dy_p7, dx_p7})
    );
    wire signed [P7_W-1:0] lo7 = mul2[P7_W-1:0];  // dx * A_R' fits: A_R' < 2**(ROM_WORD_BITS-1)
    wire signed [P7_W-1:0] lo8 = mul3[P7_W-1:0];
    // dx 2^(ROM_WORD_BITS-1), sign-extended to P7_W bits, when A_R's top bit is set
    wire [P7_W-1:0] top7 = ar_top_p7 ? {dx_p7[WM-1], dx_p7, {ARL_W{1'b0}}} : {P7_W{1'b0}};
    wire [P7_W-1:0] top8 = ar_top_p7 ? {dy_p7[WM-1], dy_p7, {ARL_W{1'b0}}} : {P7_W{1'b0}};
    wire signed [P7_W-1:0] p7, p8;
    ts_add #(.W(P7_W)) u_p7_sum (.clk(clk), .en(en), .a(lo7), .b(top7), .s(p7));
    ts_add #(.W(P7_W)) u_p8_sum (.clk(clk), .en(en), .a(lo8), .b(top8), .s(p8));

    wire signed [W-1:0] ox, oy;
    ts_narrow #(.IN_W(P7_W), .SHIFT(G + FR), .OUT_W(W)) u_rnd_x (.clk(clk), .en(en), .din(p7), .dout(ox));
    ts_narrow #(.IN_W(P7_W), .SHIFT(G + FR), .OUT_W(W)) u_rnd_y (.clk(clk), .en(en), .din(p8), .dout(oy));
    ts_delay #(.DATA_W(W), .DEPTH(L_RES - L_AN)) u_az_res (.clk(clk), .en(en), .din(az_out), .dout(az_res));

    assign res = {az_res, oy, ox};
endmodule

`default_nettype wire
