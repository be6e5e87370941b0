`timescale 1ns / 1ps
`default_nettype none
// ts_mul: one multiplier block; registered (input and output registers, `TS_MUL_LAT cycles) or combinational.

`include "ts_lat.vh"

// p = a * b exactly, each operand signed or unsigned (p is signed when either is).
// In simulation a behavioural product; when synthesised for ECP5 (TS_ECP5 defined)
// a MULT18X18D with its input and output registers clocked by clk and enabled by
// en (Yosys's synth_ecp5 infers the multiplier but never its registers, and without
// them the block runs below 200 MHz). Operands wider than the primitive's 18-bit
// ports fall back to the behavioural product with the same registers: Yosys splits
// it over several blocks joined by fabric adders, correct but slower.
module ts_mul #(
    // width of a, bits
    parameter integer A_W = 18,
    // 1: a is two's complement; 0: unsigned
    parameter integer A_SIGNED = 1,
    // width of b, bits
    parameter integer B_W = 18,
    // 1: b is two's complement; 0: unsigned
    parameter integer B_SIGNED = 1,
    // 1: input and output registers (latency `TS_MUL_LAT); 0: combinational
    parameter integer REGISTERED = 1
) (
    input  wire                 clk,
    input  wire                 en,   // every register of the block loads
    input  wire [      A_W-1:0] a,
    input  wire [      B_W-1:0] b,
    output wire [A_W + B_W-1:0] p
);
    localparam integer P_W = A_W + B_W;

    generate
        if (A_W < 2 || B_W < 2 || (A_SIGNED != 0 && A_SIGNED != 1) || (B_SIGNED != 0 && B_SIGNED != 1)
            || (REGISTERED != 0 && REGISTERED != 1)) begin : g_bad_params
            initial $fatal(1, "ts_mul: A_W=%0d B_W=%0d A_SIGNED=%0d B_SIGNED=%0d REGISTERED=%0d: expected widths >= 2, flags 0 or 1",
                           A_W, B_W, A_SIGNED, B_SIGNED, REGISTERED);
        end
        if (`TS_MUL_LAT != 2) begin : g_bad_latency
            initial $fatal(1, "ts_mul: `TS_MUL_LAT=%0d, but the block has an input and an output register (2)", `TS_MUL_LAT);
        end
    endgenerate

    // operands extended to the product width: the product modulo 2**P_W is exact
    function automatic [P_W-1:0] product(input [A_W-1:0] x, input [B_W-1:0] y);
        reg [P_W-1:0] xe, ye;
        begin
            xe = {{(P_W - A_W) {A_SIGNED != 0 && x[A_W-1]}}, x};
            ye = {{(P_W - B_W) {B_SIGNED != 0 && y[B_W-1]}}, y};
            product = xe * ye;
        end
    endfunction

`ifdef TS_ECP5
    localparam integer PORT_W = 18;  // MULT18X18D operand ports
    if (A_W <= PORT_W && B_W <= PORT_W) begin : g_dsp
        wire [PORT_W-1:0] a_ext = {{(PORT_W - A_W) {A_SIGNED != 0 && a[A_W-1]}}, a};
        wire [PORT_W-1:0] b_ext = {{(PORT_W - B_W) {B_SIGNED != 0 && b[B_W-1]}}, b};
        wire [2*PORT_W-1:0] p_full;
        localparam REG = (REGISTERED != 0) ? "CLK0" : "NONE";
        // Waiver: the product's bits above P_W repeat its sign (or are zero).
        /* verilator lint_off UNUSEDSIGNAL */
        wire [2*PORT_W-1:0] p_all = p_full;
        /* verilator lint_on UNUSEDSIGNAL */
        MULT18X18D #(
            .REG_INPUTA_CLK(REG), .REG_INPUTA_CE("CE0"), .REG_INPUTA_RST("RST0"),
            .REG_INPUTB_CLK(REG), .REG_INPUTB_CE("CE0"), .REG_INPUTB_RST("RST0"),
            .REG_PIPELINE_CLK("NONE"),
            .REG_OUTPUT_CLK(REG), .REG_OUTPUT_CE("CE0"), .REG_OUTPUT_RST("RST0"),
            .GSR("DISABLED"), .RESETMODE("SYNC")
        ) u_dsp (
            .A17(a_ext[17]), .A16(a_ext[16]), .A15(a_ext[15]), .A14(a_ext[14]), .A13(a_ext[13]), .A12(a_ext[12]),
            .A11(a_ext[11]), .A10(a_ext[10]), .A9(a_ext[9]), .A8(a_ext[8]), .A7(a_ext[7]), .A6(a_ext[6]),
            .A5(a_ext[5]), .A4(a_ext[4]), .A3(a_ext[3]), .A2(a_ext[2]), .A1(a_ext[1]), .A0(a_ext[0]),
            .B17(b_ext[17]), .B16(b_ext[16]), .B15(b_ext[15]), .B14(b_ext[14]), .B13(b_ext[13]), .B12(b_ext[12]),
            .B11(b_ext[11]), .B10(b_ext[10]), .B9(b_ext[9]), .B8(b_ext[8]), .B7(b_ext[7]), .B6(b_ext[6]),
            .B5(b_ext[5]), .B4(b_ext[4]), .B3(b_ext[3]), .B2(b_ext[2]), .B1(b_ext[1]), .B0(b_ext[0]),
            .C17(1'b0), .C16(1'b0), .C15(1'b0), .C14(1'b0), .C13(1'b0), .C12(1'b0), .C11(1'b0), .C10(1'b0),
            .C9(1'b0), .C8(1'b0), .C7(1'b0), .C6(1'b0), .C5(1'b0), .C4(1'b0), .C3(1'b0), .C2(1'b0), .C1(1'b0),
            .C0(1'b0),
            .SIGNEDA(A_SIGNED != 0), .SIGNEDB(B_SIGNED != 0), .SOURCEA(1'b0), .SOURCEB(1'b0),
            .CLK0(clk), .CLK1(1'b0), .CLK2(1'b0), .CLK3(1'b0),
            .CE0(en), .CE1(1'b0), .CE2(1'b0), .CE3(1'b0),
            .RST0(1'b0), .RST1(1'b0), .RST2(1'b0), .RST3(1'b0),
            .P35(p_full[35]), .P34(p_full[34]), .P33(p_full[33]), .P32(p_full[32]), .P31(p_full[31]),
            .P30(p_full[30]), .P29(p_full[29]), .P28(p_full[28]), .P27(p_full[27]), .P26(p_full[26]),
            .P25(p_full[25]), .P24(p_full[24]), .P23(p_full[23]), .P22(p_full[22]), .P21(p_full[21]),
            .P20(p_full[20]), .P19(p_full[19]), .P18(p_full[18]), .P17(p_full[17]), .P16(p_full[16]),
            .P15(p_full[15]), .P14(p_full[14]), .P13(p_full[13]), .P12(p_full[12]), .P11(p_full[11]),
            .P10(p_full[10]), .P9(p_full[9]), .P8(p_full[8]), .P7(p_full[7]), .P6(p_full[6]), .P5(p_full[5]),
            .P4(p_full[4]), .P3(p_full[3]), .P2(p_full[2]), .P1(p_full[1]), .P0(p_full[0])
        );
        assign p = p_all[P_W-1:0];
    end else
`endif
    if (REGISTERED != 0) begin : g_registered
        reg [A_W-1:0] a_q;
        reg [B_W-1:0] b_q;
        reg [P_W-1:0] p_q;
        always @(posedge clk) begin
            if (en) begin
                a_q <= a;
                b_q <= b;
                p_q <= product(a_q, b_q);
            end
        end
        assign p = p_q;
    end else begin : g_comb
        // Waiver: a combinational block has no clock.
        /* verilator lint_off UNUSEDSIGNAL */
        wire unused = clk ^ en;
        /* verilator lint_on UNUSEDSIGNAL */
        assign p = product(a, b);
    end
endmodule

`default_nettype wire
