`timescale 1ns / 1ps
`default_nettype none
// tbn_pipe: the TBN baseline, A' = normalize([T.A, B.A, N.A]), fully pipelined, 18 multiplications, 1 vector per clock.

`include "tanspace_spec.vh"
`include "ts_lat.vh"
`include "ts_core.vh"

// Bit-exact with model/tbn.py: 9 products for the 3x3 transform, 3 squares for
// |v|^2, the reciprocal square root by table plus one Newton step (ts_rsqrt, 3
// multiplications on 5 blocks: two are wider than one block), 3 products to scale v,
// then each rounded by its vector's shift (ts_narrow_var). Every step is a registered
// block; levels count clock edges after the operand register (level 0). LAT_MUL is
// `TS_MUL_LAT_FOR the widest operand (`TS_MUL_LAT at the defaults); LAT_NRW, LAT_ADD
// are `TS_NARROW_LAT, `TS_ADD_LAT; the rsqrt takes `TS_RSQRT_LAT_NEWTON(LAT_MUL);
// LAT_NRV = `TS_NARROW_VAR_LAT:
//
//   value                                      | ready at level                            | default
//   -------------------------------------------+-------------------------------------------+--------
//   the 9 products (row of T, B, N times A)    | LAT_MUL                                   | 2
//   the three dot products (exact)             | LAT_MUL + 2 LAT_ADD                       | 6
//   v = the dot products rounded               | L_V = LAT_MUL + 2 LAT_ADD + LAT_NRW       | 8
//   v^2; s = |v|^2 (exact)                     | L_V + LAT_MUL; + 2 LAT_ADD                | 10; 14
//   y 2^j = 1/sqrt(s)                          | L_R = L_S + `TS_RSQRT_LAT_NEWTON(LAT_MUL) | 44
//   v * y; this vector's shift from j          | L_R + LAT_MUL                             | 46
//   A' = v y 2^j rounded and saturated: result | L_R + LAT_MUL + LAT_NRV                   | 53
module tbn_pipe #(
    // W: bits per input/output component, sQ1.(W-2)
    parameter integer W = `TS_W,
    // G: guard fraction bits of the dot products v
    parameter integer G = `TS_G,
    // the rsqrt table: address bits, image (ts_core.vh)
    `TS_RSQRT_PARAMS(`TS_RSQRT_ADDR_BITS, `TS_RSQRT_FILE, W + 2),
    // sideband bits carried with each vector, unchanged (ts_shell.v; ts_axis.v's tuser, tlast, tid, tdest); 0: none
    parameter integer SIDE_W = 0
) (
    // in_data {Nz,Ny,Nx, Bz,By,Bx, Tz,Ty,Tx, Az,Ay,Ax}; out_data {A'z, A'y, A'x}, each sQ1.(W-2)
    `TS_CORE_PORTS(12 * W)
);
    localparam integer FI = W - 2;
    localparam integer WM = W + G;  // v: sQ1.FM
    localparam integer FM = FI + G;
    localparam integer PW = 2 * W;
    localparam integer DOT_W = PW + 2;
    localparam integer SW = 2 * WM;  // |v|^2 < 3 * 2**(2 WM - 2) fits 2 WM bits, unsigned
    localparam integer WR = W + 2;  // y: uQ1.(W+1)
    localparam integer FR = W + 1;
    localparam integer VY_W = WM + WR;  // v * y, signed
    // j of 1/sqrt(s), s with 2 FM fraction bits in SW bits, runs from -1 to FM: the
    // shift G + FR - j from G + FR - FM to G + FR + 1
    localparam integer SH_MIN = G + FR - FM;
    localparam integer SH_RANGE = FM + 1;
    localparam integer K_W = $clog2(SH_RANGE + 1) < 3 ? 3 : $clog2(SH_RANGE + 1);
    localparam integer LAT_MUL = `TS_MUL_LAT_FOR((WM > WR) ? WM : WR);  // every product's latency
    localparam integer LAT_NRW = `TS_NARROW_LAT;
    localparam integer LAT_ADD = `TS_ADD_LAT;
    localparam integer L_V = LAT_MUL + 2 * LAT_ADD + LAT_NRW;
    localparam integer L_S = L_V + LAT_MUL + 2 * LAT_ADD;
    localparam integer L_R = L_S + `TS_RSQRT_LAT_NEWTON(LAT_MUL);
    localparam integer L_RES = L_R + LAT_MUL + `TS_NARROW_VAR_LAT;

    // the formats it takes: tanspace/registry.py, through the generated include
    ts_formats #(.CORE("tbn_pipe"), .W(W), .G(G), `TS_LIMITS_TBN_PIPE) u_formats ();

    wire en = 1'b1;  // the datapath never stalls (ts_shell.v: credit and output FIFO)
    // Waiver: one vector per cycle, so the phase is always 0.
    /* verilator lint_off UNUSEDSIGNAL */
    `TS_CORE_SHELL(12 * W, L_RES + 1, 1);
    /* verilator lint_on UNUSEDSIGNAL */

    // ---- per row r of T, B, N: the dot product with A, rounded to v_r (level L_V) ---------------------
    wire signed [WM-1:0] v[0:2];
    wire [SW-1:0] sq[0:2];
    genvar r;
    generate
        for (r = 0; r < 3; r = r + 1) begin : g_row
            wire signed [PW-1:0] p0, p1, p2, p2_d;
            ts_mulw #(.A_W(W), .B_W(W), .LAT(LAT_MUL)) u_p0 (.clk(clk), .en(en), .a(ops[(3+3*r)*W+:W]), .b(ops[0*W+:W]), .p(p0));
            ts_mulw #(.A_W(W), .B_W(W), .LAT(LAT_MUL)) u_p1 (.clk(clk), .en(en), .a(ops[(4+3*r)*W+:W]), .b(ops[1*W+:W]), .p(p1));
            ts_mulw #(.A_W(W), .B_W(W), .LAT(LAT_MUL)) u_p2 (.clk(clk), .en(en), .a(ops[(5+3*r)*W+:W]), .b(ops[2*W+:W]), .p(p2));
            wire signed [DOT_W-1:0] s01, dot;
            ts_add #(.W(DOT_W)) u_s01 (.clk(clk), .en(en), .a({{2{p0[PW-1]}}, p0}), .b({{2{p1[PW-1]}}, p1}), .s(s01));
            ts_delay #(.DATA_W(PW), .DEPTH(LAT_ADD)) u_p2_d (.clk(clk), .en(en), .din(p2), .dout(p2_d));
            ts_add #(.W(DOT_W)) u_dot (.clk(clk), .en(en), .a(s01), .b({{2{p2_d[PW-1]}}, p2_d}), .s(dot));
            ts_narrow #(.IN_W(DOT_W), .SHIFT(FI - G), .OUT_W(WM)) u_rnd_v (.clk(clk), .en(en), .din(dot), .dout(v[r]));
            // v_r^2: 2 WM bits hold it exactly (signed product, never negative)
            ts_mulw #(.A_W(WM), .B_W(WM), .LAT(LAT_MUL)) u_sq (.clk(clk), .en(en), .a(v[r]), .b(v[r]), .p(sq[r]));
        end
    endgenerate

    // ---- s = |v|^2 (level L_S), 1/sqrt(s) = y 2^j (level L_R) ------------------------------------------
    wire [SW-1:0] sq01, sq2_d, s;
    ts_add #(.W(SW)) u_sq01 (.clk(clk), .en(en), .a(sq[0]), .b(sq[1]), .s(sq01));
    ts_delay #(.DATA_W(SW), .DEPTH(LAT_ADD)) u_sq2_d (.clk(clk), .en(en), .din(sq[2]), .dout(sq2_d));
    ts_add #(.W(SW)) u_s (.clk(clk), .en(en), .a(sq01), .b(sq2_d), .s(s));

    wire [WR-1:0] y;
    wire signed [7:0] j;
    ts_rsqrt #(
        .W         (W),
        .X_W       (SW),
        .X_FRAC    (2 * FM),
        .ADDR_BITS (RSQRT_ADDR_BITS),
        .NEWTON    (1),
        .RSQRT_FILE(RSQRT_FILE),
        .INIT      (RSQRT_INIT),
        .MUL_LAT   (LAT_MUL)
    ) u_rsqrt (
        .clk(clk),
        .en (en),
        .x  (s),
        .y  (y),
        .j  (j)
    );

    // ---- the shift of this vector: G + FR - j = SH_MIN + k, k = FM - j (level L_R + LAT_MUL) ------------------
    // Waiver: k fits K_W bits (0 <= FM - j <= FM + 1); the wider difference only holds it.
    /* verilator lint_off UNUSEDSIGNAL */
    wire signed [7:0] k_full = FM[7:0] - j;
    /* verilator lint_on UNUSEDSIGNAL */
    wire [K_W-1:0] k;
    ts_delay #(.DATA_W(K_W), .DEPTH(LAT_MUL)) u_k (.clk(clk), .en(en), .din(k_full[K_W-1:0]), .dout(k));

    // ---- A'_r = v_r y 2^j, rounded and saturated to sQ1.FI (level L_RES) -------------------------------------
    wire signed [W-1:0] out_r[0:2];
    generate
        for (r = 0; r < 3; r = r + 1) begin : g_out
            wire signed [WM-1:0] v_r;
            ts_delay #(.DATA_W(WM), .DEPTH(L_R - L_V)) u_v_r (.clk(clk), .en(en), .din(v[r]), .dout(v_r));
            wire signed [VY_W-1:0] vy;
            ts_mulw #(.A_W(WM), .B_W(WR), .B_SIGNED(0), .LAT(LAT_MUL)) u_vy (.clk(clk), .en(en), .a(v_r), .b(y), .p(vy));
            ts_narrow_var #(.IN_W(VY_W), .SH_MIN(SH_MIN), .RANGE(SH_RANGE), .OUT_W(W), .K_W(K_W)) u_rnd_o (
                .clk (clk),
                .en  (en),
                .din (vy),
                .k   (k),
                .dout(out_r[r])
            );
        end
    endgenerate

    assign res = {out_r[2], out_r[1], out_r[0]};
endmodule

`default_nettype wire
