`timescale 1ns / 1ps
`default_nettype none
// f9_pipe: formula (9) fully pipelined, 8 multipliers, 1 vector per clock, at the ECP5's DSP limit.

`include "tanspace_spec.vh"
`include "ts_lat.vh"
`include "ts_core.vh"

// Bit-exact with model/f9_fixed.py, like f9_fig2. Every multiplier is a registered
// block (ts_mul), the PROM is read through the block RAM's output register (ts_rom),
// every narrowing takes a rounding stage and a saturation stage (ts_narrow), and
// every exact sum is carried over stages of at most two stages (ts_add): no
// stage holds more than one multiplier, one carry chain of about 20 bits or one
// saturation. Levels count clock edges after the operand register (level 0, the
// shell's stage 1); LAT_MUL = `TS_MUL_LAT, LAT_ROM = `TS_ROM_LAT, LAT_NRW =
// `TS_NARROW_LAT, LAT_ADD = `TS_ADD_LAT:
//
//   value                                | ready at level                            | default
//   -------------------------------------+-------------------------------------------+--------
//   Ax*Nx, Ay*Ny, Az*Nz, Ax*Nz, Az*Nx    | LAT_MUL                                   | 2
//   Ny ^ sign, |Ny| (carry chain), clamp | 1, 2, 3                                   |
//   A_R                                  | 3 + LAT_ROM                               | 5
//   Ax*Nx + Ay*Ny, dx = Ax*Nz - Az*Nx    | LAT_MUL + LAT_ADD                         | 4
//   dot = A.N (exact)                    | LAT_MUL + 2 LAT_ADD                       | 6
//   dx rounded                           | LAT_MUL + LAT_ADD + LAT_NRW               | 6
//   A_N, A'z rounded                     | L_AN = LAT_MUL + 2 LAT_ADD + LAT_NRW      | 8
//   A_N * Ny                             | L_AN + LAT_MUL                            | 10
//   Ay 2^FM - A_N Ny (exact)             | L_AN + LAT_MUL + LAT_ADD                  | 12
//   dy rounded                           | L_DY = L_AN + LAT_MUL + LAT_ADD + LAT_NRW | 14
//   dx * A_R, dy * A_R                   | L_DY + LAT_MUL                            | 16
//   A'x, A'y rounded: the result         | L_DY + LAT_MUL + LAT_NRW                  | 18
//
// The shell (ts_shell) holds the operand register, the valid bits, the credit that
// sets in_ready and the output FIFO; its DEPTH is the result's level + 1.
// Ports (ts_core.vh): in {Nz, Ny, Nx, Az, Ay, Ax}, out {A'z, A'y, A'x}.
module f9_pipe #(
    // W: bits per input/output component, sQ1.(W-2)
    parameter integer W = `TS_W,
    // G: guard fraction bits of the intermediates A_N, dx, dy
    parameter integer G = `TS_G,
    // R: the A_R PROM's address bits (2**R entries over |Ny| in [0, 1))
    parameter integer ROM_ADDR_BITS = `TS_ROM_ADDR_BITS,
    // the A_R word, unsigned uQ(ROM_INT_BITS).(ROM_WORD_BITS - ROM_INT_BITS): its width
    parameter integer ROM_WORD_BITS = `TS_ROM_WORD_BITS,
    // and its integer bits
    parameter integer ROM_INT_BITS = `TS_ROM_INT_BITS,
    // the PROM's image file, made by make from model/spec.py
    parameter ROM_FILE = `TS_ROM_FILE,
    // the same image as one vector, for ECP5 synthesis only (ts_rom.v)
    parameter [(1 << ROM_ADDR_BITS) * ROM_WORD_BITS - 1:0] ROM_INIT = 0,
    // sideband bits carried with each vector, unchanged (ts_shell.v; ts_axis.v's tuser, tlast, tid, tdest); 0: none
    parameter integer SIDE_W = 0
) (
    `TS_CORE_PORTS(6 * W)
);
    localparam integer WM = W + G;  // A_N, dx, dy: sQ1.(W-2+G)
    localparam integer FR = ROM_WORD_BITS - ROM_INT_BITS;  // A_R's fraction bits
    localparam integer PW = 2 * W;  // a first-level product, sQ3.(2W-4)
    localparam integer P6_W = WM + W;
    localparam integer P7_W = WM + ROM_WORD_BITS;  // signed dx or dy times unsigned A_R
    `TS_F9_LATENCIES((WM > ROM_WORD_BITS) ? WM : ROM_WORD_BITS);
    localparam integer L_AR = 3 + LAT_ROM;  // A_R
    localparam integer L_DX = LAT_MUL + LAT_ADD + LAT_NRW;  // dx rounded
    localparam integer L_AN = LAT_MUL + 2 * LAT_ADD + LAT_NRW;  // A_N and A'z rounded
    localparam integer L_P6 = L_AN + LAT_MUL;  // A_N * Ny
    localparam integer L_DY = L_P6 + LAT_ADD + LAT_NRW;  // dy rounded
    localparam integer L_RES = L_DY + LAT_MUL + LAT_NRW;  // A'x, A'y rounded

    // the formats it takes: tanspace/registry.py, through the generated include
    ts_formats #(.CORE("f9_pipe"), .W(W), .G(G), .ROM_WORD_BITS(ROM_WORD_BITS), .ROM_INT_BITS(ROM_INT_BITS), `TS_LIMITS_F9_PIPE) u_formats ();

    wire en = 1'b1;  // the datapath never stalls (ts_shell.v: credit and output FIFO)
    // Waiver: one vector per cycle, so the phase is always 0.
    /* verilator lint_off UNUSEDSIGNAL */
    `TS_CORE_SHELL(6 * W, L_RES + 1, 1);
    /* verilator lint_on UNUSEDSIGNAL */

    `TS_F9_OPERANDS;

    // ---- the five first-level products ------------------------------------------------------
    wire signed [PW-1:0] p1, p2, p3, p4, p5;
    ts_mulw #(.A_W(W), .B_W(W), .LAT(LAT_MUL)) u_mul1 (.clk(clk), .en(en), .a(ax), .b(nx), .p(p1));
    ts_mulw #(.A_W(W), .B_W(W), .LAT(LAT_MUL)) u_mul2 (.clk(clk), .en(en), .a(ay), .b(ny), .p(p2));
    ts_mulw #(.A_W(W), .B_W(W), .LAT(LAT_MUL)) u_mul3 (.clk(clk), .en(en), .a(az), .b(nz), .p(p3));
    ts_mulw #(.A_W(W), .B_W(W), .LAT(LAT_MUL)) u_mul4 (.clk(clk), .en(en), .a(ax), .b(nz), .p(p4));
    ts_mulw #(.A_W(W), .B_W(W), .LAT(LAT_MUL)) u_mul5 (.clk(clk), .en(en), .a(az), .b(nx), .p(p5));

    // ---- PROM: the address (Ny copied at level 1, |Ny| at 2, clamped at 3), then the read ---------------------
    wire [ROM_WORD_BITS-1:0] ar;  // level L_AR
    f9_ar_prom #(
        .W(W), .ROM_ADDR_BITS(ROM_ADDR_BITS), .ROM_WORD_BITS(ROM_WORD_BITS), .ROM_FILE(ROM_FILE), .ROM_INIT(ROM_INIT)
    ) u_ar (.clk(clk), .en(en), .ny(ny), .ar(ar));

    // ---- the exact sums A.N and dx, then rounded: dx at L_DX, A_N and A'z at L_AN (f9_sums) --------------
    wire signed [WM-1:0] an, dx;
    wire signed [W-1:0] az_out;
    f9_sums #(.W(W), .G(G)) u_sums (
        .clk(clk), .en(en), .ax_nx(p1), .ay_ny(p2), .az_nz(p3), .ax_nz(p4), .az_nx(p5), .an(an), .az(az_out), .dx(dx)
    );

    // ---- A_N * Ny, then dy = Ay 2^FM - A_N Ny (exact), then rounded (f9_dy) -------------------------------
    wire signed [W-1:0] ny_an, ay_p6;
    ts_delay #(.DATA_W(W), .DEPTH(L_AN)) u_ny_an (.clk(clk), .en(en), .din(ny), .dout(ny_an));
    ts_delay #(.DATA_W(W), .DEPTH(L_P6)) u_ay_p6 (.clk(clk), .en(en), .din(ay), .dout(ay_p6));

    wire signed [P6_W-1:0] p6;
    ts_mulw #(.A_W(WM), .B_W(W), .LAT(LAT_MUL)) u_mul6 (.clk(clk), .en(en), .a(an), .b(ny_an), .p(p6));

    wire signed [WM-1:0] dy;
    f9_dy #(.W(W), .G(G)) u_dy (.clk(clk), .en(en), .ay(ay_p6), .an_ny(p6), .dy(dy));

    // ---- dx * A_R, dy * A_R, rounded to A'x, A'y ----------------------------------------------------------
    wire signed [WM-1:0] dx_dy;
    wire [ROM_WORD_BITS-1:0] ar_dy;
    wire signed [W-1:0] az_res;
    ts_delay #(.DATA_W(WM), .DEPTH(L_DY - L_DX)) u_dx_dy (.clk(clk), .en(en), .din(dx), .dout(dx_dy));
    ts_delay #(.DATA_W(ROM_WORD_BITS), .DEPTH(L_DY - L_AR)) u_ar_dy (.clk(clk), .en(en), .din(ar), .dout(ar_dy));
    ts_delay #(.DATA_W(W), .DEPTH(L_RES - L_AN)) u_az_res (.clk(clk), .en(en), .din(az_out), .dout(az_res));

    wire signed [P7_W-1:0] p7, p8;
    ts_mulw #(.A_W(WM), .B_W(ROM_WORD_BITS), .B_SIGNED(0), .LAT(LAT_MUL)) u_mul7 (.clk(clk), .en(en), .a(dx_dy), .b(ar_dy), .p(p7));
    ts_mulw #(.A_W(WM), .B_W(ROM_WORD_BITS), .B_SIGNED(0), .LAT(LAT_MUL)) u_mul8 (.clk(clk), .en(en), .a(dy), .b(ar_dy), .p(p8));

    wire signed [W-1:0] ox, oy;
    ts_narrow #(.IN_W(P7_W), .SHIFT(G + FR), .OUT_W(W)) u_rnd_x (.clk(clk), .en(en), .din(p7), .dout(ox));
    ts_narrow #(.IN_W(P7_W), .SHIFT(G + FR), .OUT_W(W)) u_rnd_y (.clk(clk), .en(en), .din(p8), .dout(oy));

    assign res = {az_res, oy, ox};
endmodule

`default_nettype wire
