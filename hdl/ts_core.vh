// ts_core.vh: the front every core shares (stream ports, shell, table parameters, operands), one owner each.
//
// Macros, so that each core's header reads as one line per shared part; the cores
// include this after tanspace_spec.vh (the defaults) and ts_lat.vh (the latencies).
`ifndef TS_CORE_VH
`define TS_CORE_VH

// An rsqrt table's parameters (the TBN and robust cores): address bits (1 parity bit
// + mantissa bits), the image file make generates from model/spec.py, and the same
// image as one vector of WORD_BITS_-bit words, for ECP5 synthesis only (ts_rom.v):
// W + 2 for a table of values, more with slopes beside them (ts_rsqrt.v, LINEAR).
`define TS_RSQRT_PARAMS(ADDR_BITS_DEFAULT, FILE_DEFAULT, WORD_BITS_) \
    parameter integer RSQRT_ADDR_BITS = ADDR_BITS_DEFAULT, \
    parameter RSQRT_FILE = FILE_DEFAULT, \
    parameter [(1 << RSQRT_ADDR_BITS) * (WORD_BITS_) - 1:0] RSQRT_INIT = 0

// A core's stream ports: valid/ready in and out, in_data IN_W_ bits (the registry's
// block layout: component 0 in the lowest bits; {Nz, Ny, Nx, Az, Ay, Ax} for the
// formula (9) cores), out_data {A'z, A'y, A'x}; components sQ1.(W-2); rst
// synchronous, active high; in_side and out_side the core's SIDE_W sideband bits,
// which leave with their vector (one bit, unused, at SIDE_W = 0).
`define TS_CORE_PORTS(IN_W_) \
    input  wire               clk, \
    input  wire               rst, \
    input  wire               in_valid, \
    output wire               in_ready, \
    input  wire [(IN_W_)-1:0] in_data, \
    output wire               out_valid, \
    input  wire               out_ready, \
    output wire [3*W-1:0]     out_data, \
    input  wire [(SIDE_W > 0 ? SIDE_W : 1)-1:0] in_side, \
    output wire [(SIDE_W > 0 ? SIDE_W : 1)-1:0] out_side

// The shell (ts_shell.v) between the ports and the datapath, with its datapath-side
// wires: `ops` the operand register (stage 1), `res` the result of stage DEPTH_,
// `phase` the cycle within the II_ cycles of a vector. The stream proofs
// (tanspace/formal.py) define TS_FORMAL_FREE_RESULT: the shell then takes a result
// that may be anything in every cycle, so they hold whatever the datapath computes
// (and the solver drops the datapath).
`ifdef TS_FORMAL_FREE_RESULT
`define TS_SHELL_RESULT res_free
`define TS_SHELL_RESULT_DECL (* anyseq *) wire [3*W-1:0] res_free;
`else
`define TS_SHELL_RESULT res
`define TS_SHELL_RESULT_DECL
`endif
`define TS_CORE_SHELL(IN_W_, DEPTH_, II_) \
    wire [(IN_W_)-1:0] ops; \
    wire [3*W-1:0] res; \
    wire [2:0] phase; \
    `TS_SHELL_RESULT_DECL \
    ts_shell #(.IN_W(IN_W_), .OUT_W(3 * W), .DEPTH(DEPTH_), .II(II_), .SIDE_W(SIDE_W)) u_shell ( \
        .clk(clk), .rst(rst), .in_valid(in_valid), .in_ready(in_ready), .in_data(in_data), \
        .out_valid(out_valid), .out_ready(out_ready), .out_data(out_data), \
        .in_side(in_side), .out_side(out_side), \
        .phase(phase), .ops(ops), .res(`TS_SHELL_RESULT) \
    )

// The pipelined formula (9) cores' block latencies (ts_lat.vh): LAT_MUL a product (one
// block's, or the split's when WIDEST_, the core's widest product operand, outgrows a
// block), LAT_ROM the PROM read, LAT_NRW a narrowing, LAT_ADD an exact sum. (Named so
// as not to read like the vectors A and N.)
`define TS_F9_LATENCIES(WIDEST_) \
    localparam integer LAT_MUL = `TS_MUL_LAT_FOR(WIDEST_); \
    localparam integer LAT_ROM = `TS_ROM_LAT; \
    localparam integer LAT_NRW = `TS_NARROW_LAT; \
    localparam integer LAT_ADD = `TS_ADD_LAT

// A formula (9) core's operands, signed sQ1.(W-2), from the operand register `ops`
// ({Nz, Ny, Nx, Az, Ay, Ax}, the registry's A, N blocks).
`define TS_F9_OPERANDS \
    wire signed [W-1:0] ax = ops[0*W+:W]; \
    wire signed [W-1:0] ay = ops[1*W+:W]; \
    wire signed [W-1:0] az = ops[2*W+:W]; \
    wire signed [W-1:0] nx = ops[3*W+:W]; \
    wire signed [W-1:0] ny = ops[4*W+:W]; \
    wire signed [W-1:0] nz = ops[5*W+:W]

`endif
