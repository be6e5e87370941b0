`timescale 1ns / 1ps
`default_nettype none
// ts_delay: DATA_W bits delayed by DEPTH enabled clock cycles (DEPTH = 0: a wire).

// The cores align operands that wait beside a multiplier, a ROM read or a
// narrowing with these, so every stage's timing is written once, by its latency.
module ts_delay #(
    // width of the delayed value, bits
    parameter integer DATA_W = 16,
    // register stages, >= 0
    parameter integer DEPTH = 1
) (
    input  wire              clk,
    input  wire              en,    // every stage loads
    input  wire [DATA_W-1:0] din,
    output wire [DATA_W-1:0] dout
);
    generate
        if (DATA_W < 1 || DEPTH < 0) begin : g_bad_params
            initial $fatal(1, "ts_delay: DATA_W=%0d DEPTH=%0d: expected >= 1 and >= 0", DATA_W, DEPTH);
        end
        if (DEPTH == 0) begin : g_wire
            // Waiver: a zero-depth line has no clock.
            /* verilator lint_off UNUSEDSIGNAL */
            wire unused = clk ^ en;
            /* verilator lint_on UNUSEDSIGNAL */
            assign dout = din;
        end else begin : g_line
            reg [DATA_W-1:0] line_q[0:DEPTH-1];
            always @(posedge clk) begin : shift
                integer k;
                if (en) begin
                    line_q[0] <= din;
                    for (k = 1; k < DEPTH; k = k + 1) line_q[k] <= line_q[k-1];
                end
            end
            assign dout = line_q[DEPTH-1];
        end
    endgenerate
endmodule

`default_nettype wire
