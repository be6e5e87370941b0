`timescale 1ns / 1ps
`default_nettype none
// ts_narrow: registered round-half-up by SHIFT bits, then saturation to OUT_W bits, `TS_NARROW_LAT cycles.

`include "ts_lat.vh"

// dout = clamp(floor(din / 2**SHIFT + 1/2)), the one narrowing rule of model/spec.py,
// as ts_rnd_sat computes it, split over two register stages so that no cycle holds
// both a carry chain and the saturation's LUT levels:
//   stage 1: q = (din >> (SHIFT-1)) + 1, shifted right once: the rounding add only spans
//            the bits at and above the rounding position (floor((t + 1) / 2) with
//            t = floor(din / 2**(SHIFT-1)) equals floor(din / 2**SHIFT + 1/2));
//   stage 2: q, or the nearest end of the OUT_W-bit range when it does not fit.
// The range check is made in stage 1 too, on t, beside the add (q fits exactly when
// -2**OUT_W - 1 <= t <= 2**OUT_W - 2), its terms registered, so stage 2 combines four
// flags and selects: the verdict, which reaches every output bit, no longer waits for
// an AND tree over q. With SHIFT = 0 (saturation only) stage 1 holds the range check
// alone.
module ts_narrow #(
    // input width, signed two's complement
    parameter integer IN_W  = 36,
    // fraction bits dropped, >= 0
    parameter integer SHIFT = 16,
    // output width, signed, saturating
    parameter integer OUT_W = 16
) (
    input  wire                    clk,
    input  wire                    en,    // both stages load
    input  wire signed [ IN_W-1:0] din,
    output reg  signed [OUT_W-1:0] dout
);
    localparam integer T_W = (SHIFT > 0) ? IN_W - SHIFT + 1 : IN_W;  // bits at and above the rounding position
    localparam integer Q_W = (SHIFT > 0) ? T_W : IN_W;  // the rounded value (t + 1 cannot overflow T_W + 1 bits)
`include "ts_sat.vh"

    generate
        if (SHIFT < 0 || SHIFT >= IN_W || OUT_W < 2) begin : g_bad_params
            initial $fatal(1, "ts_narrow: IN_W=%0d SHIFT=%0d OUT_W=%0d: expected 0 <= SHIFT < IN_W, OUT_W >= 2",
                           IN_W, SHIFT, OUT_W);
        end
        if (`TS_NARROW_LAT != 2) begin : g_bad_latency
            initial $fatal(1, "ts_narrow: `TS_NARROW_LAT=%0d, but the block has two register stages", `TS_NARROW_LAT);
        end
    endgenerate

    // ---- stage 1: the rounding add (SHIFT = 0: none, the range check instead) ----------------------
    reg signed [Q_W-1:0] q_q;
    generate
        if (SHIFT > 0) begin : g_round
            // Waiver: the bits below the rounding position never reach the result (floor).
            /* verilator lint_off UNUSEDSIGNAL */
            wire signed [IN_W-1:0] din_all = din;
            /* verilator lint_on UNUSEDSIGNAL */
            wire signed [T_W-1:0] t = din_all[IN_W-1:SHIFT-1];
            // Waiver: bit 0 of t + 1 is dropped by the final halving, by design.
            /* verilator lint_off UNUSEDSIGNAL */
            reg signed [T_W:0] t1;
            /* verilator lint_on UNUSEDSIGNAL */
            always @(*) t1 = {t[T_W-1], t} + {{T_W{1'b0}}, 1'b1};
            always @(posedge clk) begin
                if (en) q_q <= t1[T_W:1];
            end
        end else begin : g_exact
            always @(posedge clk) begin
                if (en) q_q <= din;
            end
        end
    endgenerate

    // ---- stage 2: saturation ---------------------------------------------------------------------
    generate
        if (Q_W <= OUT_W) begin : g_extend
            always @(posedge clk) begin
                if (en) dout <= {{(OUT_W - Q_W) {q_q[Q_W-1]}}, q_q};
            end
        end else if (SHIFT == 0) begin : g_check_first
            // nothing to round: the range check takes stage 1 (its own AND trees), so
            // stage 2 is the select alone
            reg ones_q, zeros_q;
            always @(posedge clk) begin
                if (en) begin
                    ones_q  <= &din[IN_W-1:OUT_W-1];
                    zeros_q <= ~|din[IN_W-1:OUT_W-1];
                end
            end
            always @(posedge clk) begin
                if (en) dout <= ts_saturate(ones_q | zeros_q, q_q[Q_W-1], q_q[OUT_W-1:0]);
            end
        end else begin : g_saturate
            // t = {hi, lo}, lo its low OUT_W bits: q fits when hi is 0 and lo is not all
            // ones, hi is -1, or hi is -2 and lo is all ones (t = -2**OUT_W - 1)
            localparam integer HI_W = T_W - OUT_W;
            wire [T_W-1:0] t_bits = din[IN_W-1:SHIFT-1];
            wire [HI_W-1:0] hi = t_bits[T_W-1:OUT_W];
            wire hi_minus_2;
            if (HI_W > 1) begin : g_minus_2
                assign hi_minus_2 = &hi[HI_W-1:1] & ~hi[0];
            end else begin : g_no_minus_2
                assign hi_minus_2 = 1'b0;  // one bit holds only 0 and -1
            end
            reg hi_zero_q, hi_ones_q, hi_minus_2_q, lo_ones_q;
            always @(posedge clk) begin
                if (en) begin
                    hi_zero_q    <= ~|hi;
                    hi_ones_q    <= &hi;
                    hi_minus_2_q <= hi_minus_2;
                    lo_ones_q    <= &t_bits[OUT_W-1:0];
                end
            end
            wire fits = (hi_zero_q & ~lo_ones_q) | hi_ones_q | (hi_minus_2_q & lo_ones_q);
            always @(posedge clk) begin
                if (en) dout <= ts_saturate(fits, q_q[Q_W-1], q_q[OUT_W-1:0]);
            end
        end
    endgenerate
endmodule

`default_nettype wire
