`timescale 1ns / 1ps
`default_nettype none
// f9_fig2: formula (9) on Fig. 2's resources, 5 multipliers with MUL5 time-shared, 1 vector per 4 cycles.

`include "tanspace_spec.vh"
`include "ts_core.vh"

// Formula (9):  A_N = A.N,  A_R = 1/sqrt(1 - Ny^2) (PROM),
//               A'x = (Ax Nz - Az Nx) A_R,  A'y = (Ay - Ny A_N) A_R,  A'z = A_N.
// Bit-exact with model/f9_fixed.py (every narrowing: round half up, saturate).
//
// Cycle table (the faithful reading of Fig. 2: MUL1-MUL4 make four first-level
// products at once, MUL5 behind MX1/MX2 does the other four in successive cycles).
// The operand registers RG1-RG6 (ops, in the shell) load at the end of C3 of the
// previous vector; RG5, the PROM's address, is Ny's part of them (its |Ny| and clamp
// formed in C0 on the way to the PROM's own address register); RG10 is the PROM's output.
//
//   cycle | MUL1  | MUL2  | MUL3  | MUL4  | MUL5 (MX1 x MX2) | adders          | registers loaded at the end
//   ------+-------+-------+-------+-------+------------------+-----------------+---------------------------------
//   C0    | Ax*Nx | Ay*Ny | Az*Nz | Ax*Nz | Az  * Nx         | SUM1, SUB1      | an_q, dx_q, az_q; RG10 <= PROM[RG5]
//   C1    |   -   |   -   |   -   |   -   | an_q * Ny        | SUB2            | dy_q
//   C2    |   -   |   -   |   -   |   -   | dx_q * RG10      | round           | ax_q
//   C3    |   -   |   -   |   -   |   -   | dy_q * RG10      | round           | out (A'x, A'y, A'z); next ops, RG5
//
// Throughput 1 vector / 4 cycles (MUL5 is busy every cycle). The stream front and
// back are the shell every core shares (ts_shell): a vector arriving in C0-C2 waits
// in its skid, and the result enters its output FIFO at the end of C3.
// Ports (ts_core.vh): in {Nz, Ny, Nx, Az, Ay, Ax}, out {A'z, A'y, A'x}.
module f9_fig2 #(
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
    localparam integer FI = W - 2;  // fraction bits of inputs and outputs
    localparam integer WM = W + G;  // A_N, dx, dy: sQ1.(FI+G)
    localparam integer FR = ROM_WORD_BITS - ROM_INT_BITS;  // A_R's fraction bits
    localparam integer PW = 2 * W;  // a first-level product, sQ3.(2FI)
    localparam integer DOT_W = PW + 2;  // a sum of three
    localparam integer DY_W = WM + W + 1;  // Ay 2^(FI+G) - A_N Ny
    localparam integer M5A_W = WM;  // MX1: Az, an_q, dx_q, dy_q
    localparam integer M5B_W = (ROM_WORD_BITS + 1 > W) ? ROM_WORD_BITS + 1 : W;  // MX2: Nx, Ny, A_R
    localparam integer M5_W = M5A_W + M5B_W;

    // the formats it takes: tanspace/registry.py, through the generated include
    ts_formats #(.CORE("f9_fig2"), .W(W), .G(G), .ROM_WORD_BITS(ROM_WORD_BITS), .ROM_INT_BITS(ROM_INT_BITS), `TS_LIMITS_F9_FIG2) u_formats ();

    // ---- the shell: operand register (RG1-RG6), phase, valid bits, output FIFO ------------------------
    `TS_CORE_SHELL(6 * W, 4, 4);
    // Waiver: four cycles per vector: the phase's two low bits tell them apart.
    /* verilator lint_off UNUSEDSIGNAL */
    wire [2:0] phase_all = phase;
    /* verilator lint_on UNUSEDSIGNAL */
    wire [1:0] phase_q = phase_all[1:0];
    wire en = 1'b1;  // the datapath never stalls (ts_shell.v: credit and output FIFO)

    // ---- RG5: the PROM address, from Ny in the operand register -----------------------------------------
    wire [ROM_ADDR_BITS-1:0] addr_q;
    f9_ar_addr #(
        .W            (W),
        .ROM_ADDR_BITS(ROM_ADDR_BITS)
    ) u_addr (
        .clk (clk),
        .en  (1'b0),
        .ny  (ops[4*W+:W]),
        .addr(addr_q)
    );

    `TS_F9_OPERANDS;

    // ---- PROM: RG10 <= A_R[RG5] ------------------------------------------------------
    wire [ROM_WORD_BITS-1:0] ar_q;  // RG10

    ts_rom #(
        .ADDR_BITS(ROM_ADDR_BITS),
        .WORD_BITS(ROM_WORD_BITS),
        .OUTREG   (0),
        .ROM_FILE (ROM_FILE),
        .INIT     (ROM_INIT)
    ) u_prom (
        .clk   (clk),
        .en    (phase_q == 2'd0),
        .addr  (addr_q),
        .data_q(ar_q)
    );

    // ---- MUL1-MUL5 behind MX1/MX2, SUM1, SUB1, SUB2 ---------------------------------------
    // (combinational arithmetic sits in always blocks: see ts_rnd_sat.v, simulation speed)
    reg signed [   WM-1:0] an_q, dx_q, dy_q;
    reg signed [    W-1:0] az_q, ax_q;
    reg signed [M5A_W-1:0] mx1;
    reg signed [M5B_W-1:0] mx2;
    wire signed [  PW-1:0] mul1, mul2, mul3, mul4;
    wire signed [M5_W-1:0] mul5;
    reg signed [  DOT_W-1:0] dot;
    reg signed [     PW:0] dx_full;
    reg signed [   DY_W-1:0] dy_full;

    always @(*) begin
        case (phase_q)
            2'd0: begin
                mx1 = {{(M5A_W - W + 1) {az[W-1]}}, az[W-2:0]};
                mx2 = {{(M5B_W - W + 1) {nx[W-1]}}, nx[W-2:0]};
            end
            2'd1: begin
                mx1 = an_q;
                mx2 = {{(M5B_W - W + 1) {ny[W-1]}}, ny[W-2:0]};
            end
            2'd2: begin
                mx1 = dx_q;
                mx2 = {{(M5B_W - ROM_WORD_BITS) {1'b0}}, ar_q};
            end
            default: begin
                mx1 = dy_q;
                mx2 = {{(M5B_W - ROM_WORD_BITS) {1'b0}}, ar_q};
            end
        endcase
    end

    // MUL1-MUL5: the multiplier blocks without registers (Fig. 2 has none inside a cycle)
    ts_mul #(.A_W(W), .B_W(W), .REGISTERED(0)) u_mul1 (.clk(clk), .en(en), .a(ax), .b(nx), .p(mul1));
    ts_mul #(.A_W(W), .B_W(W), .REGISTERED(0)) u_mul2 (.clk(clk), .en(en), .a(ay), .b(ny), .p(mul2));
    ts_mul #(.A_W(W), .B_W(W), .REGISTERED(0)) u_mul3 (.clk(clk), .en(en), .a(az), .b(nz), .p(mul3));
    ts_mul #(.A_W(W), .B_W(W), .REGISTERED(0)) u_mul4 (.clk(clk), .en(en), .a(ax), .b(nz), .p(mul4));
    ts_mul #(.A_W(M5A_W), .B_W(M5B_W), .REGISTERED(0)) u_mul5 (.clk(clk), .en(en), .a(mx1), .b(mx2), .p(mul5));

    always @(*) begin
        dot = {{2{mul1[PW-1]}}, mul1} + {{2{mul2[PW-1]}}, mul2} + {{2{mul3[PW-1]}}, mul3};  // SUM1, exact
        // part-selects are unsigned in Verilog: every operand is sign-extended explicitly
        dx_full = $signed({mul4[PW-1], mul4}) - $signed({mul5[PW-1], mul5[PW-1:0]});  // SUB1 (C0), exact
        // SUB2 (C1: MUL5 = an_q*Ny): Ay aligned to FM+FI fraction bits, exact
        dy_full = ($signed({{(DY_W - W) {ay[W-1]}}, ay}) <<< (FI + G)) - $signed(mul5[DY_W-1:0]);
    end

    wire signed [WM-1:0] an_d, dx_d, dy_d;
    wire signed [ W-1:0] az_d, prod_d;

    ts_rnd_sat #(.IN_W(DOT_W), .SHIFT(FI - G), .OUT_W(WM)) u_rnd_an (.din(dot), .dout(an_d));
    ts_rnd_sat #(.IN_W(DOT_W), .SHIFT(FI), .OUT_W(W)) u_rnd_az (.din(dot), .dout(az_d));
    ts_rnd_sat #(.IN_W(PW + 1), .SHIFT(FI - G), .OUT_W(WM)) u_rnd_dx (.din(dx_full), .dout(dx_d));
    ts_rnd_sat #(.IN_W(DY_W), .SHIFT(FI), .OUT_W(WM)) u_rnd_dy (.din(dy_full), .dout(dy_d));
    // C2 and C3: (dx or dy) * A_R back to sQ1.FI
    ts_rnd_sat #(.IN_W(M5_W), .SHIFT(G + FR), .OUT_W(W)) u_rnd_prod (.din(mul5), .dout(prod_d));

    always @(posedge clk) begin
        if (en) begin
            case (phase_q)
                2'd0: begin
                    an_q <= an_d;
                    dx_q <= dx_d;
                    az_q <= az_d;
                end
                2'd1: dy_q <= dy_d;
                2'd2: ax_q <= prod_d;
                default: ;
            endcase
        end
    end

    // ---- the result (C3): A'y rounded in this cycle; the shell's FIFO takes it ----------------------------
    assign res = {az_q, prod_d, ax_q};
endmodule

`default_nettype wire
