`timescale 1ns / 1ps
`default_nettype none
// ts_narrow_var: round half up by a per-vector shift (SH_MIN + k bits), saturate to OUT_W bits, `TS_NARROW_VAR_LAT stages.

`include "ts_lat.vh"

// dout = clamp(floor(din / 2**(SH_MIN + k) + 1/2)), exactly, for k in 0..RANGE (a
// shift below 1, SH_MIN + k <= 0, is an exact left shift before the clamp, as
// model/fixed.py's round_shift has it). The variable shift is a barrel shifter,
// then the rounding add and the saturation, spread over seven register stages:
//   0. din and k registered here: k selects a multiplexer for every bit, so each
//      instance keeps a copy of its own, decoded (Yosys would merge identical copies:
//      the block's always is marked keep), rather than share one with a fanout of hundreds;
//   1. shift right by whole groups of four (an AND-OR over the one-hot groups);
//   2. shift right by the rest (a 4-to-1 multiplexer): t = floor(din / 2**(shift-1));
//   3, 4. t + 1 (ts_add: a carry chain split in two);
//   5. halve; whether the bits above the output's sign are all ones, all zeros, in
//      groups of 16;
//   6. the groups' verdicts combined: the rounded value or the nearest end of the range.
module ts_narrow_var #(
    // input width, signed two's complement
    parameter integer IN_W = 36,
    // the smallest shift (may be zero or negative: a left shift)
    parameter integer SH_MIN = 3,
    // the shifts run from SH_MIN to SH_MIN + RANGE
    parameter integer RANGE = 17,
    // output width, signed, saturating
    parameter integer OUT_W = 16,
    // bits of k
    parameter integer K_W = 5
) (
    input  wire                    clk,
    input  wire                    en,    // every stage loads
    input  wire signed [ IN_W-1:0] din,
    input  wire        [  K_W-1:0] k,     // this vector's shift is SH_MIN + k, k <= RANGE
    output wire signed [OUT_W-1:0] dout
);
    localparam integer LEFT = (SH_MIN < 1) ? 1 - SH_MIN : 0;  // widen first so that every shift is >= 1
    localparam integer S1 = SH_MIN + LEFT;  // the smallest shift after widening, >= 1
    localparam integer X_W = IN_W + LEFT;
    localparam integer T_W = X_W - S1 + 1;  // t = floor(x / 2**(S1 - 1 + k)): at most T_W bits
    localparam integer COARSE = RANGE / 4 + 1;  // group shifts 0, 4, ..
`include "ts_sat.vh"

    generate
        if (IN_W < 2 || RANGE < 0 || OUT_W < 2 || T_W < 2 || K_W < 3 || (1 << K_W) <= RANGE) begin : g_bad_params
            initial $fatal(1, "ts_narrow_var: IN_W=%0d SH_MIN=%0d RANGE=%0d OUT_W=%0d K_W=%0d: expected a shift range the input covers, 3 <= K_W, RANGE < 2**K_W",
                           IN_W, SH_MIN, RANGE, OUT_W, K_W);
        end
        if (`TS_NARROW_VAR_LAT != 5 + `TS_ADD_LAT) begin : g_bad_latency
            initial $fatal(1, "ts_narrow_var: `TS_NARROW_VAR_LAT=%0d: expected 5 + `TS_ADD_LAT", `TS_NARROW_VAR_LAT);
        end
    endgenerate

    // ---- 0: this instance's copies of din and of k, the coarse part decoded one-hot ----------------------
    reg signed [IN_W-1:0] din_q;
    reg [COARSE-1:0] coarse_q;
    reg [1:0] fine_q;
    always @(posedge clk) begin
        if (en) din_q <= din;
    end
    (* keep *)
    always @(posedge clk) begin : s0_k
        integer g;
        if (en) begin
            for (g = 0; g < COARSE; g = g + 1) coarse_q[g] <= {{(32 - K_W + 2) {1'b0}}, k[K_W-1:2]} == g;
            fine_q <= k[1:0];
        end
    end

    // the input widened and shifted right by the fixed part, S1 - 1 (wiring)
    // Waiver: the bits below the smallest shift never reach the result (floor).
    /* verilator lint_off UNUSEDSIGNAL */
    wire signed [X_W-1:0] x_all;
    /* verilator lint_on UNUSEDSIGNAL */
    generate
        if (LEFT > 0) begin : g_widen
            assign x_all = {din_q, {LEFT{1'b0}}};
        end else begin : g_as_is
            assign x_all = din_q;
        end
    endgenerate
    wire signed [T_W-1:0] t0 = x_all[X_W-1:S1-1];

    // ---- 1: by 4 (k / 4) ----------------------------------------------------------------------------
    reg signed [T_W-1:0] c_d, shifted;
    always @(*) begin : s1_coarse
        integer g;
        c_d = {T_W{1'b0}};
        for (g = 0; g < COARSE; g = g + 1) begin
            shifted = t0 >>> (4 * g);  // signed on its own: inside the AND it would shift logically
            c_d = c_d | ({T_W{coarse_q[g]}} & shifted);
        end
    end
    reg signed [T_W-1:0] c_q;
    reg [1:0] k_lo_q;
    always @(posedge clk) begin
        if (en) begin
            c_q    <= c_d;
            k_lo_q <= fine_q;
        end
    end

    // ---- 2: by the rest (k mod 4): t ------------------------------------------------------------------
    reg signed [T_W-1:0] t_q;
    always @(posedge clk) begin
        if (en) t_q <= c_q >>> k_lo_q;
    end

    // ---- 3, 4: t + 1 ------------------------------------------------------------------------------------
    // Waiver: bit 0 of t + 1 is dropped by the halving.
    /* verilator lint_off UNUSEDSIGNAL */
    wire [T_W:0] u;
    /* verilator lint_on UNUSEDSIGNAL */
    ts_add #(.W(T_W + 1)) u_inc (.clk(clk), .en(en), .a({t_q[T_W-1], t_q}), .b({{T_W{1'b0}}, 1'b1}), .s(u));
    wire signed [T_W-1:0] q = u[T_W:1];  // floor((t + 1) / 2) = the rounded value

    // ---- 5, 6: saturation: the bits above the output's sign, checked in groups, then selected ---------------
    // A group of 16 bits is two LUT levels in stage 5, so stage 6 only combines a few
    // verdicts beside the select (with groups of four, the verdicts' AND and the select
    // were three levels and the slowest path of several cores).
    localparam integer C_W = T_W - OUT_W + 1;  // bits that must all equal the sign to fit
    localparam integer GRP = 16;
    localparam integer NG = (C_W + GRP - 1) / GRP;
    reg signed [OUT_W-1:0] dout_q;
    generate
        if (T_W <= OUT_W) begin : g_extend
            reg signed [OUT_W-1:0] ext_q;
            always @(posedge clk) begin
                if (en) begin
                    ext_q  <= {{(OUT_W - T_W) {q[T_W-1]}}, q};
                    dout_q <= ext_q;
                end
            end
        end else begin : g_saturate
            // padded with copies of the sign, which change no group's verdict
            wire [GRP*NG-1:0] top = {{(GRP * NG - C_W) {q[T_W-1]}}, q[T_W-1:OUT_W-1]};
            reg [NG-1:0] ones_q, zeros_q;
            reg [OUT_W-1:0] low_q;
            reg sign_q;
            always @(posedge clk) begin : s5_groups
                integer gi;
                if (en) begin
                    for (gi = 0; gi < NG; gi = gi + 1) begin
                        ones_q[gi]  <= &top[GRP*gi+:GRP];
                        zeros_q[gi] <= ~|top[GRP*gi+:GRP];
                    end
                    low_q  <= q[OUT_W-1:0];
                    sign_q <= q[T_W-1];
                end
            end
            always @(posedge clk) begin
                if (en) dout_q <= ts_saturate(&ones_q | &zeros_q, sign_q, low_q);
            end
        end
    endgenerate
    assign dout = dout_q;
endmodule

`default_nettype wire
