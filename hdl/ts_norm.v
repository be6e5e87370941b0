`timescale 1ns / 1ps
`default_nettype none
// ts_norm: leading one of an unsigned word and the word shifted to put it on top, `TS_NORM_LAT stages.

`include "ts_lat.vh"

// p = position of the most significant one of x (0 when x = 0), xn = x << (X_W-1-p).
// A priority encoder and a barrel shifter over 36 bits are several LUT levels deep;
// here they are spread over four register stages of at most about three levels:
//   1. per group of 4 bits: any one set, and the highest one's place in the group;
//   2. the leading group, one-hot;
//   3. the word shifted by whole groups to put the leading group on top (AND-OR);
//   4. the shift within the group (a 4-to-1 multiplexer), and p.
module ts_norm #(
    // width of x, bits
    parameter integer X_W = 36
) (
    input  wire                 clk,
    input  wire                 en,   // every stage loads
    input  wire [      X_W-1:0] x,
    output wire [$clog2(X_W)-1:0] p,
    output wire [      X_W-1:0] xn
);
    localparam integer G = (X_W + 3) / 4;  // groups of four bits, the top one padded with zeros
    localparam integer XP_W = 4 * G;
    localparam integer P_W = $clog2(X_W);
    localparam integer GI_W = (G > 1) ? $clog2(G) : 1;

    generate
        if (X_W < 4 || X_W > 64) begin : g_bad_params
            initial $fatal(1, "ts_norm: X_W=%0d: expected 4..64", X_W);
        end
        if (`TS_NORM_LAT != 4) begin : g_bad_latency
            initial $fatal(1, "ts_norm: `TS_NORM_LAT=%0d, but the block has four register stages", `TS_NORM_LAT);
        end
    endgenerate

    wire [XP_W-1:0] xp = {{(XP_W - X_W) {1'b0}}, x};

    // ---- 1: per group: any bit set, the highest one's place ------------------------------------------
    reg [XP_W-1:0] x1_q;
    reg [G-1:0] f1_q;
    reg [2*G-1:0] pos1_q;
    always @(posedge clk) begin : s1
        integer i;
        if (en) begin
            x1_q <= xp;
            for (i = 0; i < G; i = i + 1) begin
                f1_q[i] <= |xp[4*i+:4];
                pos1_q[2*i+:2] <= xp[4*i+3] ? 2'd3 : xp[4*i+2] ? 2'd2 : xp[4*i+1] ? 2'd1 : 2'd0;
            end
        end
    end

    // ---- 2: the leading group, one-hot (the word and the places wait beside it) -------------------------
    wire [XP_W-1:0] x2_q;
    wire [2*G-1:0] pos2_q;
    ts_delay #(.DATA_W(XP_W + 2 * G), .DEPTH(1)) u_s2 (.clk(clk), .en(en), .din({pos1_q, x1_q}), .dout({pos2_q, x2_q}));
    reg [G-1:0] h2_q;
    always @(posedge clk) begin : s2
        integer i;
        if (en) for (i = 0; i < G; i = i + 1) h2_q[i] <= f1_q[i] & ~|(f1_q >> (i + 1));
    end

    // ---- 3: shift by whole groups; the group's index and the place within it ---------------------------
    reg [XP_W-1:0] xc_d;
    reg [GI_W-1:0] gi_d;
    reg [1:0] pos_d;
    always @(*) begin : s3_select
        integer i;
        xc_d = {XP_W{1'b0}};
        gi_d = {GI_W{1'b0}};
        pos_d = 2'd0;
        for (i = 0; i < G; i = i + 1) begin
            xc_d = xc_d | ({XP_W{h2_q[i]}} & (x2_q << (4 * (G - 1 - i))));
            gi_d = gi_d | ({GI_W{h2_q[i]}} & i[GI_W-1:0]);
            pos_d = pos_d | ({2{h2_q[i]}} & pos2_q[2*i+:2]);
        end
    end
    reg [XP_W-1:0] xc3_q;
    reg [GI_W-1:0] gi3_q;
    reg [1:0] pos3_q;
    always @(posedge clk) begin
        if (en) begin
            xc3_q  <= xc_d;
            gi3_q  <= gi_d;
            pos3_q <= pos_d;
        end
    end

    // ---- 4: shift within the group; p ----------------------------------------------------------------
    reg [XP_W-1:0] xn4_q;
    reg [P_W-1:0] p4_q;
    // Waiver: p fits P_W bits (p < X_W); the wider sum only holds it.
    /* verilator lint_off UNUSEDSIGNAL */
    wire [GI_W+1:0] p_full = {gi3_q, pos3_q};
    /* verilator lint_on UNUSEDSIGNAL */
    always @(posedge clk) begin
        if (en) begin
            xn4_q <= xc3_q << (2'd3 - pos3_q);
            p4_q  <= p_full[P_W-1:0];
        end
    end

    // Waiver: the padding below the normalised word is always zero.
    /* verilator lint_off UNUSEDSIGNAL */
    wire [XP_W-1:0] xn_all = xn4_q;
    /* verilator lint_on UNUSEDSIGNAL */
    assign xn = xn_all[XP_W-1-:X_W];
    assign p = p4_q;
endmodule

`default_nettype wire
