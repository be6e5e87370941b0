`timescale 1ns / 1ps
`default_nettype none
// ts_rnd_sat: drop SHIFT fraction bits rounding half up, then saturate to OUT_W bits (signed).

// dout = clamp(floor(din / 2**SHIFT + 1/2)): the one narrowing rule of model/spec.py.
// Written as a combinational always block: Icarus evaluates procedural arithmetic
// word by word, continuous-assignment adders bit by bit (several times slower).
module ts_rnd_sat #(
    // input width, signed two's complement
    parameter integer IN_W  = 36,
    // fraction bits dropped, >= 0
    parameter integer SHIFT = 16,
    // output width, signed, saturating
    parameter integer OUT_W = 16
) (
    input  wire signed [ IN_W-1:0] din,
    output reg  signed [OUT_W-1:0] dout
);
    localparam integer SUM_W = IN_W + 1;  // one more bit: adding half an LSB cannot overflow
    localparam integer Q_W = SUM_W - SHIFT;  // width of the shifted value
    localparam [SUM_W-1:0] HALF = (SHIFT > 0) ? ({{(SUM_W - 1) {1'b0}}, 1'b1} << (SHIFT - 1)) : {SUM_W{1'b0}};
`include "ts_sat.vh"

    generate
        if (SHIFT < 0 || SHIFT >= IN_W || OUT_W < 2 || Q_W > 64) begin : g_bad_params
            initial $fatal(1, "ts_rnd_sat: IN_W=%0d SHIFT=%0d OUT_W=%0d: expected 0 <= SHIFT < IN_W, OUT_W >= 2",
                           IN_W, SHIFT, OUT_W);
        end
    endgenerate

    // Waiver: the SHIFT fraction bits below the rounding point are dropped by design.
    /* verilator lint_off UNUSEDSIGNAL */
    reg signed [SUM_W-1:0] biased;
    /* verilator lint_on UNUSEDSIGNAL */
    reg signed [Q_W-1:0] q;

    generate
        if (Q_W <= OUT_W) begin : g_extend
            always @(*) begin
                biased = {din[IN_W-1], din} + HALF;
                q = biased[SUM_W-1:SHIFT];  // arithmetic shift right
                dout = {{(OUT_W - Q_W + 1) {q[Q_W-1]}}, q[Q_W-2:0]};
            end
        end else begin : g_saturate
            always @(*) begin
                biased = {din[IN_W-1], din} + HALF;
                q = biased[SUM_W-1:SHIFT];
                // in range when the bits above the output's sign all equal the sign
                dout = ts_saturate(&q[Q_W-1:OUT_W-1] | ~|q[Q_W-1:OUT_W-1], q[Q_W-1], q[OUT_W-1:0]);
            end
        end
    endgenerate
endmodule

`default_nettype wire
