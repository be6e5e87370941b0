`timescale 1ns / 1ps
`default_nettype none
// f9_ar_prom: the pipelined formula (9) cores' A_R PROM: |Ny| and its clamp, then the read through the block RAM's output register.

`include "tanspace_spec.vh"
`include "ts_lat.vh"

// A_R(|Ny|) is ready 3 + `TS_ROM_LAT cycles after ny: f9_ar_addr's three stages (Ny
// copied, |Ny|, the clamp), then ts_rom's address and output registers.
module f9_ar_prom #(
    // W: bits of Ny, sQ1.(W-2)
    parameter integer W = `TS_W,
    // R: address bits (2**R entries over |Ny| in [0, 1))
    parameter integer ROM_ADDR_BITS = `TS_ROM_ADDR_BITS,
    // the unsigned A_R word
    parameter integer ROM_WORD_BITS = `TS_ROM_WORD_BITS,
    // the image file make generates from model/spec.py
    parameter ROM_FILE = `TS_ROM_FILE,
    // the same image as one vector (ECP5 synthesis only; see ts_rom.v)
    parameter [(1 << ROM_ADDR_BITS) * ROM_WORD_BITS - 1:0] ROM_INIT = 0
) (
    input  wire                            clk,
    input  wire                            en,
    input  wire signed [W-1:0]             ny,
    output wire        [ROM_WORD_BITS-1:0] ar
);
    wire [ROM_ADDR_BITS-1:0] addr;
    f9_ar_addr #(.W(W), .ROM_ADDR_BITS(ROM_ADDR_BITS), .PIPELINED(1)) u_addr (.clk(clk), .en(en), .ny(ny), .addr(addr));
    ts_rom #(
        .ADDR_BITS(ROM_ADDR_BITS),
        .WORD_BITS(ROM_WORD_BITS),
        .OUTREG   (1),
        .ROM_FILE (ROM_FILE),
        .INIT     (ROM_INIT)
    ) u_prom (
        .clk   (clk),
        .en    (en),
        .addr  (addr),
        .data_q(ar)
    );
endmodule

`default_nettype wire
