`timescale 1ns / 1ps
`default_nettype none
// MULT18X18D: a behavioural model of the Lattice ECP5 18x18 multiplier block, for gate-level simulation.

// Yosys ships only a black box for MULT18X18D (share/lattice/cells_bb_ecp5.v); this
// model covers the modes tanspace's netlists use, and stops elaboration on any other:
//   - clock CLK0, clock enable CE0, reset RST0 (synchronous: RESETMODE "SYNC") for
//     every register that is enabled;
//   - the A and B input registers, the pipeline register and the output register,
//     each on (REG_*_CLK = "CLK0") or off ("NONE"): the product is A x B delayed by
//     one cycle per register that is on;
//   - SIGNEDA, SIGNEDB: A and B two's complement or unsigned, each on its own
//     (the sign inputs pass through the input registers with their operands);
//   - no C input, no cascade (SOURCEA = SOURCEB = 0), no multiplier bypass.
// The cascade and register-output ports (SRIA, SRIB, SROA, SROB, ROA, ROB, ROC) and
// SIGNEDP are not declared: no tanspace netlist connects them, and one that did would
// fail to elaborate here rather than read a value this model made up.
// Tested on its own against NumPy products (tests/test_ecp5.py).
module MULT18X18D (
    input  wire A17, A16, A15, A14, A13, A12, A11, A10, A9, A8, A7, A6, A5, A4, A3, A2, A1, A0,
    input  wire B17, B16, B15, B14, B13, B12, B11, B10, B9, B8, B7, B6, B5, B4, B3, B2, B1, B0,
    input  wire C17, C16, C15, C14, C13, C12, C11, C10, C9, C8, C7, C6, C5, C4, C3, C2, C1, C0,
    input  wire SIGNEDA, SIGNEDB, SOURCEA, SOURCEB,
    input  wire CLK3, CLK2, CLK1, CLK0, CE3, CE2, CE1, CE0, RST3, RST2, RST1, RST0,
    output wire P35, P34, P33, P32, P31, P30, P29, P28, P27, P26, P25, P24, P23, P22, P21, P20, P19, P18,
    output wire P17, P16, P15, P14, P13, P12, P11, P10, P9, P8, P7, P6, P5, P4, P3, P2, P1, P0
);
    parameter REG_INPUTA_CLK = "NONE";
    parameter REG_INPUTA_CE = "CE0";
    parameter REG_INPUTA_RST = "RST0";
    parameter REG_INPUTB_CLK = "NONE";
    parameter REG_INPUTB_CE = "CE0";
    parameter REG_INPUTB_RST = "RST0";
    parameter REG_INPUTC_CLK = "NONE";
    parameter REG_INPUTC_CE = "CE0";
    parameter REG_INPUTC_RST = "RST0";
    parameter REG_PIPELINE_CLK = "NONE";
    parameter REG_PIPELINE_CE = "CE0";
    parameter REG_PIPELINE_RST = "RST0";
    parameter REG_OUTPUT_CLK = "NONE";
    parameter REG_OUTPUT_CE = "CE0";
    parameter REG_OUTPUT_RST = "RST0";
    parameter CLK0_DIV = "ENABLED";
    parameter CLK1_DIV = "ENABLED";
    parameter CLK2_DIV = "ENABLED";
    parameter CLK3_DIV = "ENABLED";
    parameter HIGHSPEED_CLK = "NONE";
    parameter GSR = "ENABLED";
    parameter CAS_MATCH_REG = "FALSE";
    parameter SOURCEB_MODE = "B_SHIFT";
    parameter MULT_BYPASS = "DISABLED";
    parameter RESETMODE = "SYNC";

    // ---- the modes this model covers ----------------------------------------------------------------
    localparam IN_A = REG_INPUTA_CLK == "CLK0";
    localparam IN_B = REG_INPUTB_CLK == "CLK0";
    localparam PIPE = REG_PIPELINE_CLK == "CLK0";
    localparam OUT = REG_OUTPUT_CLK == "CLK0";

    initial begin
        if ((REG_INPUTA_CLK != "CLK0" && REG_INPUTA_CLK != "NONE") || (REG_INPUTB_CLK != "CLK0" && REG_INPUTB_CLK != "NONE")
            || (REG_PIPELINE_CLK != "CLK0" && REG_PIPELINE_CLK != "NONE")
            || (REG_OUTPUT_CLK != "CLK0" && REG_OUTPUT_CLK != "NONE")
            || REG_INPUTC_CLK != "NONE" || MULT_BYPASS != "DISABLED" || CAS_MATCH_REG != "FALSE"
            || RESETMODE != "SYNC" || HIGHSPEED_CLK != "NONE"
            || (IN_A && (REG_INPUTA_CE != "CE0" || REG_INPUTA_RST != "RST0"))
            || (IN_B && (REG_INPUTB_CE != "CE0" || REG_INPUTB_RST != "RST0"))
            || (PIPE && (REG_PIPELINE_CE != "CE0" || REG_PIPELINE_RST != "RST0"))
            || (OUT && (REG_OUTPUT_CE != "CE0" || REG_OUTPUT_RST != "RST0"))) begin
            $display("MULT18X18D %m: a mode this model does not cover: registers on CLK0/CE0/RST0 or NONE only, no C register, bypass, cascade match, async reset or high-speed clock");
            $finish(1);
        end
    end

    wire [17:0] a = {A17, A16, A15, A14, A13, A12, A11, A10, A9, A8, A7, A6, A5, A4, A3, A2, A1, A0};
    wire [17:0] b = {B17, B16, B15, B14, B13, B12, B11, B10, B9, B8, B7, B6, B5, B4, B3, B2, B1, B0};

    // the cascade and the C input are not modelled: they must be idle
    always @(*) begin
        if (SOURCEA === 1'b1 || SOURCEB === 1'b1) begin
            $display("MULT18X18D %m: SOURCEA/SOURCEB (cascade) set: not covered by this model");
            $finish(1);
        end
    end

    // ---- registers ------------------------------------------------------------------------------------
    reg [17:0] a_q, b_q;
    reg        sa_q, sb_q;
    reg [35:0] pipe_q, out_q;

    always @(posedge CLK0) begin
        if (RST0) begin
            a_q  <= 18'd0;
            sa_q <= 1'b0;
        end else if (CE0) begin
            a_q  <= a;
            sa_q <= SIGNEDA;
        end
        if (RST0) begin
            b_q  <= 18'd0;
            sb_q <= 1'b0;
        end else if (CE0) begin
            b_q  <= b;
            sb_q <= SIGNEDB;
        end
    end

    wire [17:0] a_m = IN_A ? a_q : a;
    wire [17:0] b_m = IN_B ? b_q : b;
    wire sa_m = IN_A ? sa_q : SIGNEDA;
    wire sb_m = IN_B ? sb_q : SIGNEDB;
    wire [35:0] a_x = {{18{sa_m & a_m[17]}}, a_m};
    wire [35:0] b_x = {{18{sb_m & b_m[17]}}, b_m};
    wire [35:0] prod = a_x * b_x;  // modulo 2**36: the exact product of the extended operands

    always @(posedge CLK0) begin
        if (RST0) pipe_q <= 36'd0;
        else if (CE0) pipe_q <= prod;
    end
    wire [35:0] p_m = PIPE ? pipe_q : prod;
    always @(posedge CLK0) begin
        if (RST0) out_q <= 36'd0;
        else if (CE0) out_q <= p_m;
    end
    wire [35:0] p = OUT ? out_q : p_m;

    assign {P35, P34, P33, P32, P31, P30, P29, P28, P27, P26, P25, P24, P23, P22, P21, P20, P19, P18,
            P17, P16, P15, P14, P13, P12, P11, P10, P9, P8, P7, P6, P5, P4, P3, P2, P1, P0} = p;
endmodule

`default_nettype wire
