`timescale 1ns / 1ps
`default_nettype none
// f9_sums: formula (9)'s first sums from the five first-level products: A_N = A.N and dx = Ax Nz - Az Nx, exact, then rounded.

`include "ts_lat.vh"

// The pipelined formula (9) cores (f9_pipe, f9_fig2_ii2) share these steps; clock
// edges count from the products' arrival (level 0 here), LAT_ADD = `TS_ADD_LAT,
// N = `TS_NARROW_LAT:
//   Ax Nx + Ay Ny, dx (exact, PW + 1 bits)     | LAT_ADD
//   dot = A.N (exact, DOT_W bits)              | 2 LAT_ADD
//   dx rounded to sQ1.(FI + G)                 | LAT_ADD + LAT_NRW
//   A_N rounded to sQ1.(FI + G), A'z to sQ1.FI | 2 LAT_ADD + LAT_NRW
// each rounding the one narrowing rule of model/spec.py (ts_narrow).
module f9_sums #(
    // W: bits per input/output component, sQ1.(W-2)
    parameter integer W = 16,
    // G: guard fraction bits of A_N and dx
    parameter integer G = 2
) (
    input  wire                    clk,
    input  wire                    en,     // every stage loads
    input  wire signed [2*W-1:0]   ax_nx,  // the products, sQ3.(2 FI) each
    input  wire signed [2*W-1:0]   ay_ny,
    input  wire signed [2*W-1:0]   az_nz,
    input  wire signed [2*W-1:0]   ax_nz,
    input  wire signed [2*W-1:0]   az_nx,
    output wire signed [W+G-1:0]   an,     // A_N, sQ1.(FI + G), at 2 LAT_ADD + LAT_NRW
    output wire signed [W-1:0]     az,     // A'z = A_N rounded to the output, sQ1.FI, at 2 LAT_ADD + LAT_NRW
    output wire signed [W+G-1:0]   dx      // dx, sQ1.(FI + G), at LAT_ADD + LAT_NRW
);
    localparam integer FI = W - 2;
    localparam integer WM = W + G;
    localparam integer PW = 2 * W;
    localparam integer DOT_W = PW + 2;  // a sum of three products
    localparam integer LAT_ADD = `TS_ADD_LAT;

    generate
        if (G < 0 || G > FI) begin : g_bad_params
            initial $fatal(1, "f9_sums: W=%0d G=%0d: expected 0 <= G <= W - 2", W, G);
        end
    endgenerate

    wire signed [DOT_W-1:0] s12, dot;
    wire signed [PW-1:0] az_nz_s12;
    wire signed [PW:0] dx_full;
    ts_add #(.W(DOT_W)) u_s12 (.clk(clk), .en(en), .a({{2{ax_nx[PW-1]}}, ax_nx}), .b({{2{ay_ny[PW-1]}}, ay_ny}), .s(s12));
    ts_delay #(.DATA_W(PW), .DEPTH(LAT_ADD)) u_az_nz_s12 (.clk(clk), .en(en), .din(az_nz), .dout(az_nz_s12));
    ts_add #(.W(DOT_W)) u_dot (.clk(clk), .en(en), .a(s12), .b({{2{az_nz_s12[PW-1]}}, az_nz_s12}), .s(dot));
    ts_add #(.W(PW + 1), .SUB(1)) u_dx (.clk(clk), .en(en), .a({ax_nz[PW-1], ax_nz}), .b({az_nx[PW-1], az_nx}), .s(dx_full));

    ts_narrow #(.IN_W(DOT_W), .SHIFT(FI - G), .OUT_W(WM)) u_rnd_an (.clk(clk), .en(en), .din(dot), .dout(an));
    ts_narrow #(.IN_W(DOT_W), .SHIFT(FI), .OUT_W(W)) u_rnd_az (.clk(clk), .en(en), .din(dot), .dout(az));
    ts_narrow #(.IN_W(PW + 1), .SHIFT(FI - G), .OUT_W(WM)) u_rnd_dx (.clk(clk), .en(en), .din(dx_full), .dout(dx));
endmodule

`default_nettype wire
