`timescale 1ns / 1ps
`default_nettype none
// ts_out_reg: a core's output register; out_valid and out_data come straight from its flip-flops.

// A result loads when the core presents one (load); the register empties when
// the sink takes it. `busy` (full and not being taken) tells the core to hold a
// result that wants in. Every core ends in one of these.
module ts_out_reg #(
    // width of one output vector, bits
    parameter integer DATA_W = 48
) (
    input  wire              clk,
    input  wire              rst,        // synchronous, active high
    input  wire              load,       // a result enters this cycle
    input  wire [DATA_W-1:0] data_d,
    output wire              busy,       // full and not read this cycle
    output wire              out_valid,
    input  wire              out_ready,
    output wire [DATA_W-1:0] out_data
);
    generate
        if (DATA_W < 1) begin : g_bad_width
            initial $fatal(1, "ts_out_reg: DATA_W=%0d: expected >= 1", DATA_W);
        end
    endgenerate

    reg              out_valid_q;
    reg [DATA_W-1:0] out_data_q;

    assign busy = out_valid_q & ~out_ready;

    always @(posedge clk) begin
        if (rst) begin
            out_valid_q <= 1'b0;
        end else if (load) begin
            out_valid_q <= 1'b1;  // a new result replaces one being read in the same cycle
        end else if (out_ready) begin
            out_valid_q <= 1'b0;
        end
    end

    always @(posedge clk) begin
        if (load) out_data_q <= data_d;
    end

    assign out_valid = out_valid_q;
    assign out_data  = out_data_q;
endmodule

`default_nettype wire
