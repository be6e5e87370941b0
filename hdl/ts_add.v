`timescale 1ns / 1ps
`default_nettype none
// ts_add: a registered W-bit sum or difference, its carry chain split over STAGES register stages.

`include "ts_lat.vh"

// s = a + b (SUB = 0) or a - b (SUB = 1), modulo 2**W: the caller sign-extends the
// operands to W bits. The operands are cut into STAGES chunks of ceil(W / STAGES)
// bits; stage k adds chunk k and the carry (or borrow) out of stage k-1, the chunks
// above wait in registers and the sums below are carried along. At the default two
// stages a 36-bit sum holds an 18-bit carry chain per cycle: about 20 bits reach
// 200 MHz at speed grade 6 with room for routing. The latency is STAGES, whatever W.
module ts_add #(
    // width of the operands and the sum, bits
    parameter integer W = 36,
    // 1: a - b; 0: a + b
    parameter integer SUB = 0,
    // register stages (the latency), >= 1
    parameter integer STAGES = `TS_ADD_LAT
) (
    input  wire         clk,
    input  wire         en,    // every stage loads
    input  wire [W-1:0] a,
    input  wire [W-1:0] b,
    output wire [W-1:0] s
);
    localparam integer K = STAGES;
    localparam integer C = (W + K - 1) / K;  // chunk width; the last chunk may be narrower or empty

    generate
        if (W < 1 || (SUB != 0 && SUB != 1) || STAGES < 1) begin : g_bad_params
            initial $fatal(1, "ts_add: W=%0d SUB=%0d STAGES=%0d: expected W >= 1, SUB 0 or 1, STAGES >= 1", W, SUB, STAGES);
        end
    endgenerate

    genvar k;
    generate
        for (k = 1; k <= K; k = k + 1) begin : g_stage
            localparam integer LO = (k - 1) * C;
            localparam integer HI = (k * C < W) ? k * C : W;  // this stage's chunk: bits [HI-1:LO], maybe none
            // What enters stage k: the ports, or stage k-1's registers. Each stage's own
            // wires, not slices of one row vector per operand: a vector driven in parts
            // costs Icarus a strength-aware merge of all its bits whenever any part changes.
            // Waiver: a stage reads only its own chunk of the operands and the bits below
            // it of the sum; the rest is dropped (Yosys removes it).
            /* verilator lint_off UNUSEDSIGNAL */
            wire [W-1:0] a_in, b_in, s_in;
            /* verilator lint_on UNUSEDSIGNAL */
            wire c_in;
            if (k == 1) begin : g_ports
                assign a_in = a;
                assign b_in = b;
                assign s_in = {W{1'b0}};
                assign c_in = 1'b0;  // no carry (sum) or borrow (difference) into the first chunk
            end else begin : g_chain
                assign a_in = g_stage[k-1].a_q;
                assign b_in = g_stage[k-1].b_q;
                assign s_in = g_stage[k-1].s_q;
                assign c_in = g_stage[k-1].c_q;
            end
            // Waiver: the last stage's operand registers and carry are not read (Yosys removes them).
            /* verilator lint_off UNUSEDSIGNAL */
            reg [W-1:0] a_q, b_q;
            reg c_q;
            /* verilator lint_on UNUSEDSIGNAL */
            reg [W-1:0] s_q;
            if (HI > LO) begin : g_chunk
                // The carry (or borrow) in rides below the chunk as an extra bit pair, so each
                // chunk is one two-operand adder or subtractor, one carry chain with no LUT
                // before or after it:
                //   sum:        {a, 1} + {b, c} = 2 (a + b + c) + 1, carry out the top bit
                //   difference: {a, 0} - {b, c} = 2 (a - b - c) + c, borrow out the sign
                // Waiver: bit 0 of the widened result only carries the carry in.
                /* verilator lint_off UNUSEDSIGNAL */
                reg  [HI-LO+1:0] wide;
                /* verilator lint_on UNUSEDSIGNAL */
                always @(*) begin
                    if (SUB != 0) wide = {1'b0, a_in[HI-1:LO], 1'b0} - {1'b0, b_in[HI-1:LO], c_in};
                    else wide = {1'b0, a_in[HI-1:LO], 1'b1} + {1'b0, b_in[HI-1:LO], c_in};
                end
                wire [HI-LO-1:0] chunk = wide[HI-LO:1];
                wire carry = wide[HI-LO+1];
                always @(posedge clk) begin
                    if (en) begin
                        a_q <= a_in;
                        b_q <= b_in;
                        s_q <= s_in;
                        s_q[HI-1:LO] <= chunk;
                        c_q <= carry;
                    end
                end
            end else begin : g_empty  // W < STAGES: nothing left to add, the sum only waits
                always @(posedge clk) begin
                    if (en) begin
                        s_q <= s_in;
                        c_q <= c_in;
                        a_q <= a_in;
                        b_q <= b_in;
                    end
                end
            end
        end
    endgenerate

    assign s = g_stage[K].s_q;
endmodule

`default_nettype wire
