`timescale 1ns / 1ps
`default_nettype none
// ts_skid: one-entry skid in front of a core's operand register, so that in_ready is a register.

// The core loads op_data into its first stage when `take` is high; a vector that
// arrives while the core cannot take it waits here. in_ready depends on state only,
// never combinationally on out_ready or take, so every stream output of a core is
// driven by a flip-flop.
module ts_skid #(
    // width of one input vector, bits
    parameter integer DATA_W = 96
) (
    input  wire              clk,
    input  wire              rst,       // synchronous, active high
    input  wire              in_valid,
    output wire              in_ready,
    input  wire [DATA_W-1:0] in_data,
    input  wire              take,      // the core's first stage loads this cycle
    output wire              op_valid,  // a vector is offered to the core
    output wire [DATA_W-1:0] op_data
);
    generate
        if (DATA_W < 1) begin : g_bad_width
            initial $fatal(1, "ts_skid: DATA_W=%0d: expected >= 1", DATA_W);
        end
    endgenerate

    reg              skid_valid_q;
    reg [DATA_W-1:0] skid_data_q;

    wire accept = in_valid & ~skid_valid_q;

    assign in_ready = ~skid_valid_q;
    assign op_valid = skid_valid_q | accept;
    assign op_data  = skid_valid_q ? skid_data_q : in_data;

    always @(posedge clk) begin
        if (rst) begin
            skid_valid_q <= 1'b0;
        end else if (take) begin
            skid_valid_q <= 1'b0;  // the core took the skid entry, or the port's vector
        end else if (accept) begin
            skid_valid_q <= 1'b1;
        end
    end

    // data only moves with a vector: X on in_data while in_valid is low never enters
    always @(posedge clk) begin
        if (!take && accept) skid_data_q <= in_data;
    end
endmodule

`default_nettype wire
