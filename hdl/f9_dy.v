`timescale 1ns / 1ps
`default_nettype none
// f9_dy: formula (9)'s dy = Ay 2^(FI + G) - A_N Ny, exact, then rounded to sQ1.(FI + G).

`include "ts_lat.vh"

// Shared by the pipelined formula (9) cores (f9_pipe, f9_fig2_ii2): ay and the
// product A_N Ny arrive together; dy is ready `TS_ADD_LAT + `TS_NARROW_LAT clock
// edges later, rounded by the one narrowing rule of model/spec.py (ts_narrow).
module f9_dy #(
    // W: bits per input/output component, sQ1.(W-2)
    parameter integer W = 16,
    // G: guard fraction bits of A_N and dy
    parameter integer G = 2
) (
    input  wire                    clk,
    input  wire                    en,     // every stage loads
    input  wire signed [W-1:0]     ay,     // sQ1.FI
    input  wire signed [2*W+G-1:0] an_ny,  // A_N Ny, sQ3.(2 FI + G)
    output wire signed [W+G-1:0]   dy      // sQ1.(FI + G)
);
    localparam integer FI = W - 2;
    localparam integer WM = W + G;
    localparam integer P6_W = WM + W;  // A_N Ny
    localparam integer DY_W = P6_W + 1;  // their difference, exact

    wire signed [DY_W-1:0] dy_full;
    ts_add #(.W(DY_W), .SUB(1)) u_dy (
        .clk(clk),
        .en (en),
        .a  ($signed({{(DY_W - W) {ay[W-1]}}, ay}) <<< (FI + G)),
        .b  ({an_ny[P6_W-1], an_ny}),
        .s  (dy_full)
    );
    ts_narrow #(.IN_W(DY_W), .SHIFT(FI), .OUT_W(WM)) u_rnd_dy (.clk(clk), .en(en), .din(dy_full), .dout(dy));
endmodule

`default_nettype wire
