`timescale 1ns / 1ps
`default_nettype none
// ts_stream_contract: a core's valid/ready stream contract as formal properties, seen from its ports only.

// ts_shell instantiates this under FORMAL (Yosys `read -formal`), on the ports it
// shares with its core, so every core is checked with its own DEPTH and II; the
// shell and its FIFO add the invariants that link this checker's counters to their
// state, which k-induction needs (ts_shell.v, ts_fifo.v). Properties, with rst free
// (a reset of any length, at any time, one cycle included):
//   hold      out_valid and out_data hold while out_valid and not out_ready
//             (not in the tasks below: with the sink always ready it is vacuous)
//   phantom   no output without an accepted input not yet read (after a reset too)
//   capacity  vectors accepted and not yet read never exceed CAPACITY
// TS_FORMAL_SINK_READY assumes out_ready high; with it,
//   latency   (TS_FORMAL_LATENCY) a vector leaves within LATENCY clock edges of the
//             edge that accepted it; at II = 1, exactly LATENCY edges after it
//   sideband  (TS_FORMAL_SIDEBAND) a vector's sideband leaves with it, unchanged: one
//             vector, picked by the solver, has its in_side recorded at acceptance and
//             compared with out_side when it is read (inductive once the proof's depth
//             covers a vector's trip, as the latency of an II > 1 core)
// The watched vector (TS_FORMAL_WATCH) serves both.
// and with in_valid assumed high too (TS_FORMAL_FULL_RATE),
//   rate      after the first, an input is accepted exactly every II cycles, and
//             the first within FIRST_ACCEPT edges of a reset
module ts_stream_contract #(
    // width of one output word, bits (the result and its sideband)
    parameter integer OUT_W = 48,
    // sideband bits (ts_shell.v); 0: none
    parameter integer SIDE_W = 0,
    // clock cycles per vector
    parameter integer II = 1,
    // vectors the core may hold (accepted, not yet read)
    parameter integer CAPACITY = 9,
    // clock edges from acceptance to the output's read, the sink always ready, at most
    parameter integer LATENCY = 20,
    // clock edges from the end of a reset to the first acceptance, inputs always valid, at most
    parameter integer FIRST_ACCEPT = 2
) (
    input  wire             clk,
    input  wire             rst,
    input  wire             in_valid,
    input  wire             in_ready,
    input  wire [(SIDE_W > 0 ? SIDE_W : 1)-1:0] in_side,
    input  wire             out_valid,
    input  wire             out_ready,
    input  wire [OUT_W-1:0] out_data,
    input  wire [(SIDE_W > 0 ? SIDE_W : 1)-1:0] out_side,
    // vectors accepted and not yet read, for the shell's invariants
    output wire [CNT_W-1:0] inflight,
    // accepted[k]: a vector was accepted k cycles ago (the latency task, II = 1), for the same
    output wire [LATENCY:1] accepted,
    // the watched vector (TS_FORMAL_WATCH): whether there is one, its place among the
    // vectors inside (1: the next read), its sideband as it came in; for the same
    output wire watching,
    output wire [CNT_W-1:0] watched_ahead,
    output wire [(SIDE_W > 0 ? SIDE_W : 1)-1:0] watched_side
);
    localparam integer CNT_W = $clog2(CAPACITY + 2);
    localparam integer AGE_W = $clog2(LATENCY + 2);
    localparam integer GAP_W = $clog2(II + FIRST_ACCEPT + 2);

`ifdef FORMAL
    wire accept = in_valid & in_ready;
    wire pop = out_valid & out_ready;

    // the proof starts in reset
    reg f_past = 1'b0;
    always @(posedge clk) f_past <= 1'b1;
    always @(*) if (!f_past) assume(rst);

    // ---- counting: accepted minus read --------------------------------------------------------
    reg [CNT_W-1:0] count_q = 0;
    always @(posedge clk) begin
        if (rst) count_q <= 0;
        else count_q <= count_q + accept - pop;
    end
    assign inflight = count_q;

    always @(*) begin
        if (f_past && !rst) begin
            phantom : assert (!out_valid || count_q != 0);
            capacity : assert (count_q <= CAPACITY);
        end
    end

`ifdef TS_FORMAL_SINK_READY
    always @(*) assume(out_ready);
`else
    // ---- hold under backpressure (no stall happens when the sink is always ready) ------------------
    reg stalled_q = 1'b0;
    reg [OUT_W-1:0] held_q;
    always @(posedge clk) begin
        stalled_q <= !rst && out_valid && !out_ready;
        held_q <= out_data;
    end
    always @(*) begin
        if (stalled_q && !rst) begin
            hold_valid : assert (out_valid);
            hold_data : assert (out_data == held_q);
        end
    end
`endif

`ifdef TS_FORMAL_LATENCY
    // ---- latency, one vector per cycle: with the sink ready, a vector is read exactly
    // LATENCY cycles after the one that accepted it, and only then --------------------------------
    reg [LATENCY:1] accepted_q = 0;
    always @(posedge clk) begin
        if (rst) accepted_q <= 0;
        else accepted_q <= {accepted_q[LATENCY-1:1], accept};
    end
    assign accepted = accepted_q;
    always @(*) if (II == 1 && f_past && !rst) exact_latency : assert (out_valid == accepted_q[LATENCY]);
`endif

`ifdef TS_FORMAL_WATCH
    // ---- one vector, picked by the solver, is watched from acceptance to read ----------------------
    (* anyseq *) wire pick;
    reg watch_q = 1'b0;
    reg [CNT_W-1:0] ahead_q;  // its place in the queue of vectors not yet read (1: next out)
    reg [AGE_W-1:0] age_q;  // clock edges since the edge that accepted it
    reg [(SIDE_W > 0 ? SIDE_W : 1)-1:0] side_q;  // its sideband, as it came in
    always @(posedge clk) begin
        if (rst) begin
            watch_q <= 1'b0;
        end else if (!watch_q) begin
            if (accept && pick) begin
                watch_q <= 1'b1;
                ahead_q <= count_q + 1'b1 - pop;
                age_q <= 1;
                side_q <= in_side;
            end
        end else begin
            if (pop) ahead_q <= ahead_q - 1'b1;
            if (pop && ahead_q == 1) watch_q <= 1'b0;
            if (age_q <= LATENCY) age_q <= age_q + 1'b1;
        end
    end
    assign watching = watch_q;
    assign watched_ahead = ahead_q;
    assign watched_side = side_q;
    always @(*) begin
`ifdef TS_FORMAL_LATENCY
        // (at II = 1 exact_latency says more, and is inductive in a few steps)
        if (II > 1 && watch_q && !rst) begin
            latency : assert (age_q <= LATENCY);
            watched_inside : assert (ahead_q >= 1 && ahead_q <= count_q);
        end
`endif
`ifdef TS_FORMAL_SIDEBAND
        if (watch_q && !rst) begin
            side_inside : assert (ahead_q >= 1 && ahead_q <= count_q);
            if (SIDE_W > 0 && pop && ahead_q == 1) side_unchanged : assert (out_side == side_q);
        end
`endif
    end
`endif

`ifdef TS_FORMAL_FULL_RATE
    always @(*) assume(in_valid);

    // ---- rate: edges since the last acceptance, or since the end of the last reset -----------------
    reg seen_q = 1'b0;
    reg [GAP_W-1:0] gap_q = 0;
    always @(posedge clk) begin
        if (rst) begin
            seen_q <= 1'b0;
            gap_q <= 0;
        end else begin
            if (accept) seen_q <= 1'b1;
            if (accept) gap_q <= 1;
            else if (gap_q <= II + FIRST_ACCEPT) gap_q <= gap_q + 1'b1;
        end
    end
    always @(*) begin
        if (f_past && !rst) begin
            if (seen_q) begin
                rate_gap : assert (gap_q <= II);
                rate_exact : assert (!accept || gap_q == II);
            end else begin
                first_accept : assert (gap_q <= FIRST_ACCEPT);
            end
        end
    end
`endif
`ifndef TS_FORMAL_LATENCY
    assign accepted = {LATENCY{1'b0}};
`endif
`ifndef TS_FORMAL_WATCH
    assign watching = 1'b0;
    assign watched_ahead = {CNT_W{1'b0}};
    assign watched_side = 0;
`endif
`else
    assign inflight = {CNT_W{1'b0}};
    assign accepted = {LATENCY{1'b0}};
    assign watching = 1'b0;
    assign watched_ahead = {CNT_W{1'b0}};
    assign watched_side = 0;
`endif
endmodule

`default_nettype wire
