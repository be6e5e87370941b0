`timescale 1ns / 1ps
`default_nettype none
// ts_axis: any tanspace core behind AXI4-Stream ports, its sideband (tuser, tlast, tid, tdest) leaving with its vector.

`include "tanspace_spec.vh"

// The face is wires and lane padding; the sideband rides in the core's shell beside
// its vector (ts_shell.v: through the skid, a line of registers as deep as the
// datapath, and the output FIFO, in the same word as the result), so it comes out in
// the beat of that vector's result. The credit scheme is the core's: tready is the
// core's in_ready, a flip-flop.
//
// tdata: one W-bit component per byte-aligned lane of LANE = 8 * ceil(W / 8) bits,
// component 0 in the lowest lane (AXI's byte order: lane k is tdata[k*LANE +: LANE]);
// the input's components are the registry's blocks in order ({Nz, Ny, Nx, Az, Ay, Ax}
// from the top for the formula (9) cores, A, T, B, N for TBN), the one-bit blocks
// (f9_robust's axis select) in one more byte lane above them, bit 0 first. An input
// lane's bits above W are ignored; an output lane holds its sQ1.(W-2) component
// sign-extended. tkeep and tstrb are absent: every lane of every beat is valid.
// The sideband word is {tdest, tid, tuser, tlast}, each present only when its width
// parameter is above 0; an absent signal's port is one bit wide, ignored on input
// and 0 on output. aresetn is synchronous, active low (AXI's ARESETn).
module ts_axis #(
    // the most characters of a core's name
    parameter integer NAME_CHARS = 16,
    // the core: the top module of a tanspace/registry.py entry (f9_fig2, f9_fig2_ii2,
    // f9_pipe, tbn_pipe, f9_robust)
    parameter [8*NAME_CHARS-1:0] CORE = "f9_pipe",
    // W: bits per input/output component, sQ1.(W-2)
    parameter integer W = `TS_W,
    // G: guard fraction bits of the intermediates (the core's)
    parameter integer G = `TS_G,
    // the A_R PROM of the formula (9) cores: address bits, word bits, integer bits, image
    // (the cores' headers; unused by the others)
    parameter integer ROM_ADDR_BITS = `TS_ROM_ADDR_BITS,
    parameter integer ROM_WORD_BITS = `TS_ROM_WORD_BITS,
    parameter integer ROM_INT_BITS = `TS_ROM_INT_BITS,
    parameter ROM_FILE = `TS_ROM_FILE,
    // the A_R image as one vector, for ECP5 synthesis only (ts_rom.v)
    parameter ROM_INIT = 0,
    // the rsqrt table of tbn_pipe and f9_robust: address bits (0: unset; required by
    // those cores, whose tables differ: tanspace/registry.py's hdl_params), image
    parameter integer RSQRT_ADDR_BITS = 0,
    parameter RSQRT_FILE = "",
    // the rsqrt image as one vector, for ECP5 synthesis only (ts_rom.v)
    parameter RSQRT_INIT = 0,
    // f9_robust's configuration (hdl/f9_robust.v)
    parameter integer FINE = 0,
    parameter integer NORMALIZE_N = 1,
    parameter integer NEWTON = 0,
    parameter integer AXIS_SELECT = 1,
    // tuser bits carried with each vector; 0: none
    parameter integer USER_W = 0,
    // 1: tlast carried with each vector (end of a line); 0: none
    parameter integer LAST_EN = 0,
    // tid bits; 0: none
    parameter integer ID_W = 0,
    // tdest bits; 0: none
    parameter integer DEST_W = 0
) (
    aclk,
    aresetn,
    s_axis_tdata,
    s_axis_tvalid,
    s_axis_tready,
    s_axis_tuser,
    s_axis_tlast,
    s_axis_tid,
    s_axis_tdest,
    m_axis_tdata,
    m_axis_tvalid,
    m_axis_tready,
    m_axis_tuser,
    m_axis_tlast,
    m_axis_tid,
    m_axis_tdest
);
    // the core's name compared at one width (a string is as wide as its characters)
    localparam [8*NAME_CHARS-1:0] FIG2 = "f9_fig2", FIG2_II2 = "f9_fig2_ii2", PIPE = "f9_pipe";
    localparam [8*NAME_CHARS-1:0] TBN = "tbn_pipe", ROBUST = "f9_robust";
    localparam [0:0] IS_TBN = CORE == TBN, IS_ROBUST = CORE == ROBUST, IS_FIG2 = CORE == FIG2;
    localparam [0:0] IS_FIG2_II2 = CORE == FIG2_II2, IS_PIPE = CORE == PIPE;
    // the core's input blocks (the registry's, through the generated include)
    localparam integer COMPONENTS = IS_TBN ? `TS_COMPONENTS_TBN_PIPE : IS_ROBUST ? `TS_COMPONENTS_F9_ROBUST
        : IS_FIG2 ? `TS_COMPONENTS_F9_FIG2 : IS_FIG2_II2 ? `TS_COMPONENTS_F9_FIG2_II2 : `TS_COMPONENTS_F9_PIPE;
    localparam integer FLAGS = IS_TBN ? `TS_FLAGS_TBN_PIPE : IS_ROBUST ? `TS_FLAGS_F9_ROBUST
        : IS_FIG2 ? `TS_FLAGS_F9_FIG2 : IS_FIG2_II2 ? `TS_FLAGS_F9_FIG2_II2 : `TS_FLAGS_F9_PIPE;
    localparam integer LANE = 8 * ((W + 7) / 8);  // one component's byte-aligned lane
    localparam integer FLAG_LANES_W = 8 * ((FLAGS + 7) / 8);  // the one-bit blocks' lanes
    localparam integer S_DATA_W = COMPONENTS * LANE + FLAG_LANES_W;
    localparam integer M_DATA_W = 3 * LANE;
    localparam integer IN_W = COMPONENTS * W + FLAGS;  // the core's in_data
    localparam integer OUT_W = 3 * W;
    // the sideband word {tdest, tid, tuser, tlast}: offsets of each part
    localparam integer LAST_BITS = LAST_EN != 0 ? 1 : 0;
    localparam integer USER_AT = LAST_BITS;
    localparam integer ID_AT = USER_AT + USER_W;
    localparam integer DEST_AT = ID_AT + ID_W;
    localparam integer SIDE_W = DEST_AT + DEST_W;
    localparam integer SIDE_BITS = SIDE_W > 0 ? SIDE_W : 1;

    // the ports, declared below the widths they take (Yosys reads no width ahead of its localparam)
    input  wire                 aclk;
    input  wire                 aresetn;
    input  wire [  S_DATA_W-1:0] s_axis_tdata;
    input  wire                 s_axis_tvalid;
    output wire                 s_axis_tready;
    input  wire [(USER_W > 0 ? USER_W : 1)-1:0] s_axis_tuser;
    input  wire                 s_axis_tlast;
    input  wire [(ID_W > 0 ? ID_W : 1)-1:0] s_axis_tid;
    input  wire [(DEST_W > 0 ? DEST_W : 1)-1:0] s_axis_tdest;
    output wire [  M_DATA_W-1:0] m_axis_tdata;
    output wire                 m_axis_tvalid;
    input  wire                 m_axis_tready;
    output wire [(USER_W > 0 ? USER_W : 1)-1:0] m_axis_tuser;
    output wire                 m_axis_tlast;
    output wire [(ID_W > 0 ? ID_W : 1)-1:0] m_axis_tid;
    output wire [(DEST_W > 0 ? DEST_W : 1)-1:0] m_axis_tdest;

    generate
        if (!(IS_TBN || IS_ROBUST || IS_FIG2 || IS_FIG2_II2 || IS_PIPE)) begin : g_bad_core
            initial $fatal(1, "ts_axis: CORE=%0s: expected f9_fig2, f9_fig2_ii2, f9_pipe, tbn_pipe or f9_robust", CORE);
        end
        if ((IS_TBN || IS_ROBUST) && RSQRT_ADDR_BITS == 0) begin : g_no_table
            initial $fatal(1, "ts_axis: CORE=%0s reads an rsqrt table: set RSQRT_ADDR_BITS and RSQRT_FILE (tanspace/registry.py's hdl_params)", CORE);
        end
        if (USER_W < 0 || ID_W < 0 || DEST_W < 0 || (LAST_EN != 0 && LAST_EN != 1)) begin : g_bad_side
            initial $fatal(1, "ts_axis: USER_W=%0d ID_W=%0d DEST_W=%0d LAST_EN=%0d: expected widths >= 0, LAST_EN 0 or 1",
                           USER_W, ID_W, DEST_W, LAST_EN);
        end
    endgenerate

    wire rst = ~aresetn;

    // ---- the lanes to the core's packed words and back ----------------------------------------------
    wire [IN_W-1:0] in_data;
    wire [OUT_W-1:0] out_data;
    genvar k;
    generate
        for (k = 0; k < COMPONENTS; k = k + 1) begin : g_in_lane
            assign in_data[k*W+:W] = s_axis_tdata[k*LANE+:W];
        end
        if (FLAGS > 0) begin : g_in_flags
            assign in_data[COMPONENTS*W+:FLAGS] = s_axis_tdata[COMPONENTS*LANE+:FLAGS];
        end
        for (k = 0; k < 3; k = k + 1) begin : g_out_lane
            assign m_axis_tdata[k*LANE+:LANE] = {{(LANE - W) {out_data[k*W+W-1]}}, out_data[k*W+:W]};
        end
    endgenerate
    // Waiver: an input lane's bits above W (and the flag lane's above FLAGS) are padding.
    /* verilator lint_off UNUSEDSIGNAL */
    wire unused_padding = ^s_axis_tdata;
    /* verilator lint_on UNUSEDSIGNAL */

    // ---- the sideband ------------------------------------------------------------------------------
    wire [SIDE_BITS-1:0] in_side;
    wire [SIDE_BITS-1:0] out_side;
    generate
        if (SIDE_W == 0) begin : g_no_side
            assign in_side = 1'b0;
        end
        if (LAST_BITS > 0) begin : g_last
            assign in_side[0] = s_axis_tlast;
            assign m_axis_tlast = out_side[0];
        end else begin : g_no_last
            assign m_axis_tlast = 1'b0;
        end
        if (USER_W > 0) begin : g_user
            assign in_side[USER_AT+:USER_W] = s_axis_tuser;
            assign m_axis_tuser = out_side[USER_AT+:USER_W];
        end else begin : g_no_user
            assign m_axis_tuser = 1'b0;
        end
        if (ID_W > 0) begin : g_id
            assign in_side[ID_AT+:ID_W] = s_axis_tid;
            assign m_axis_tid = out_side[ID_AT+:ID_W];
        end else begin : g_no_id
            assign m_axis_tid = 1'b0;
        end
        if (DEST_W > 0) begin : g_dest
            assign in_side[DEST_AT+:DEST_W] = s_axis_tdest;
            assign m_axis_tdest = out_side[DEST_AT+:DEST_W];
        end else begin : g_no_dest
            assign m_axis_tdest = 1'b0;
        end
    endgenerate
    // Waiver: an absent signal's one-bit port is there for a fixed port list only, and
    // without sideband the shell's one-bit out_side is 0.
    /* verilator lint_off UNUSEDSIGNAL */
    wire unused_side = ^{s_axis_tuser, s_axis_tlast, s_axis_tid, s_axis_tdest, out_side};
    /* verilator lint_on UNUSEDSIGNAL */

    // ---- the core ----------------------------------------------------------------------------------
    // every core's ports, the same in each branch (ts_core.vh's TS_CORE_PORTS)
`define TS_AXIS_CORE_PORTS ( \
        .clk(aclk), .rst(rst), .in_valid(s_axis_tvalid), .in_ready(s_axis_tready), .in_data(in_data), \
        .out_valid(m_axis_tvalid), .out_ready(m_axis_tready), .out_data(out_data), \
        .in_side(in_side), .out_side(out_side))
    generate
        if (IS_TBN) begin : g_core
            tbn_pipe #(
                .W(W), .G(G), .RSQRT_ADDR_BITS(RSQRT_ADDR_BITS), .RSQRT_FILE(RSQRT_FILE), .RSQRT_INIT(RSQRT_INIT),
                .SIDE_W(SIDE_W)
            ) u_core `TS_AXIS_CORE_PORTS;
        end else if (IS_ROBUST) begin : g_core
            f9_robust #(
                .W(W), .G(G), .FINE(FINE), .RSQRT_ADDR_BITS(RSQRT_ADDR_BITS), .RSQRT_FILE(RSQRT_FILE),
                .RSQRT_INIT(RSQRT_INIT), .NORMALIZE_N(NORMALIZE_N), .NEWTON(NEWTON), .AXIS_SELECT(AXIS_SELECT),
                .SIDE_W(SIDE_W)
            ) u_core `TS_AXIS_CORE_PORTS;
        end else if (IS_FIG2) begin : g_core
            f9_fig2 #(
                .W(W), .G(G), .ROM_ADDR_BITS(ROM_ADDR_BITS), .ROM_WORD_BITS(ROM_WORD_BITS),
                .ROM_INT_BITS(ROM_INT_BITS), .ROM_FILE(ROM_FILE), .ROM_INIT(ROM_INIT), .SIDE_W(SIDE_W)
            ) u_core `TS_AXIS_CORE_PORTS;
        end else if (IS_FIG2_II2) begin : g_core
            f9_fig2_ii2 #(
                .W(W), .G(G), .ROM_ADDR_BITS(ROM_ADDR_BITS), .ROM_WORD_BITS(ROM_WORD_BITS),
                .ROM_INT_BITS(ROM_INT_BITS), .ROM_FILE(ROM_FILE), .ROM_INIT(ROM_INIT), .SIDE_W(SIDE_W)
            ) u_core `TS_AXIS_CORE_PORTS;
        end else begin : g_core
            f9_pipe #(
                .W(W), .G(G), .ROM_ADDR_BITS(ROM_ADDR_BITS), .ROM_WORD_BITS(ROM_WORD_BITS),
                .ROM_INT_BITS(ROM_INT_BITS), .ROM_FILE(ROM_FILE), .ROM_INIT(ROM_INIT), .SIDE_W(SIDE_W)
            ) u_core `TS_AXIS_CORE_PORTS;
        end
    endgenerate
`undef TS_AXIS_CORE_PORTS
endmodule

`default_nettype wire
