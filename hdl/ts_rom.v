`timescale 1ns / 1ps
`default_nettype none
// ts_rom: a synchronous-read ROM whose image is read with $readmemh from a generated file.

// The image is made by `make` from model/spec.py (python -m tanspace.model.rom); it is
// never edited by hand. The registered output maps onto a block RAM's output register.
module ts_rom #(
    // address bits: the ROM holds 2**ADDR_BITS words
    parameter integer ADDR_BITS = 10,
    // bits per word
    parameter integer WORD_BITS = 18,
    // $readmemh image: a comment line, then one hex word per line
    parameter ROM_FILE = "rom.hex"
) (
    input  wire                 clk,
    input  wire                 en,      // the output register loads
    input  wire [ADDR_BITS-1:0] addr,
    output reg  [WORD_BITS-1:0] data_q
);
    localparam integer DEPTH = 1 << ADDR_BITS;

    generate
        if (ADDR_BITS < 1 || ADDR_BITS > 16 || WORD_BITS < 1) begin : g_bad_params
            initial $fatal(1, "ts_rom: ADDR_BITS=%0d WORD_BITS=%0d: expected 1..16 and >= 1", ADDR_BITS, WORD_BITS);
        end
    endgenerate

    reg [WORD_BITS-1:0] mem[0:DEPTH-1];

    initial begin
        $readmemh(ROM_FILE, mem);
`ifndef SYNTHESIS
`ifndef VERILATOR
        // Icarus only warns on a missing or short image; a ROM of X must not run silently.
        if (^mem[0] === 1'bx || ^mem[DEPTH-1] === 1'bx) $fatal(1, "ts_rom: %0s: missing or short image", ROM_FILE);
`endif
`endif
    end

    always @(posedge clk) begin
        if (en) data_q <= mem[addr];
    end
endmodule

`default_nettype wire
