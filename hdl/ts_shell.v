`timescale 1ns / 1ps
`default_nettype none
// ts_shell: the stream front and back of every core: operand register, valid bits, credit, output FIFO.

// A core is a datapath of DEPTH register stages behind this shell: the operand
// register (stage 1, `ops`) loads once every II cycles, when `phase` is II-1 and a
// vector is there; the result (`res`, a function of stage DEPTH's registers) is
// taken when the vector that made it reaches stage DEPTH. `phase` tells a
// time-shared datapath which of its II cycles it is in (0 right after a load).
//
// The datapath never stalls: every vector it holds will fit in the output FIFO,
// because in_ready is a credit check (vectors accepted and not yet read, against
// the FIFO's room), so no enable has to reach the datapath's registers (at about
// 1700 loads, such an enable alone took longer to route than a 200 MHz cycle).
// The credit is a count with its boundary flags as flip-flops, so acceptance and the
// sink's read each reach a few loads, not a thermometer of one bit per vector.
// in_ready, out_valid and out_data come from flip-flops, so no combinational path
// crosses a core. The result is registered once more here before the FIFO (so the
// core's last stage drives one register, not the FIFO's every bank: on the deep
// cores that fanout put the last choice of the rounding on the slowest path). A vector that arrives while an II > 1 datapath is mid-vector
// waits in a one-entry skid.
//
// Sideband (SIDE_W bits: ts_axis.v's tuser, tlast, tid, tdest) travels with its vector:
// through the skid and the operand register's load, a line of DEPTH - 1 registers
// beside the datapath, the result register and the FIFO, in the same word as the
// result, so it leaves in the same beat. The credit is unchanged.
module ts_shell #(
    // width of one input vector, bits
    parameter integer IN_W = 96,
    // width of one result, bits
    parameter integer OUT_W = 48,
    // register stages from the operand register (1) to the stage that holds the result, >= 2
    parameter integer DEPTH = 8,
    // clock cycles per vector, 1..8
    parameter integer II = 1,
    // sideband bits carried with each vector, unchanged; 0: none (in_side ignored, out_side 0)
    parameter integer SIDE_W = 0
) (
    input  wire             clk,
    input  wire             rst,        // synchronous, active high
    input  wire             in_valid,
    output wire             in_ready,
    input  wire [ IN_W-1:0] in_data,
    output wire             out_valid,
    input  wire             out_ready,
    output wire [OUT_W-1:0] out_data,
    input  wire [(SIDE_W > 0 ? SIDE_W : 1)-1:0] in_side,   // with in_data
    output wire [(SIDE_W > 0 ? SIDE_W : 1)-1:0] out_side,  // with out_data, in the same beat
    // ---- the datapath's side -----------------------------------------------------------------
    output wire [      2:0] phase,      // cycle of the current vector within its II cycles
    output wire [ IN_W-1:0] ops,        // stage 1: the operand register
    input  wire [OUT_W-1:0] res         // the result of the vector at stage DEPTH
);
    // Vectors between acceptance and the sink's read at full rate: DEPTH + 2 cycles
    // (the stages, the result register, the FIFO's head) at one vector per II, plus the
    // skid, the credit's one-cycle lag and the read's (pop_q).
    localparam integer IN_FLIGHT = (DEPTH + 2 + II - 1) / II + 3;
    localparam integer MEM_AW = $clog2(IN_FLIGHT);  // the FIFO's memory: 2**MEM_AW words
    // Vectors the core may hold. The FIFO's memory never overflows at this: while the
    // memory holds a word, the read register or the queue holds at least one more.
    localparam integer CAP = (1 << MEM_AW) + 1;

    generate
        if (IN_W < 1 || OUT_W < 1 || DEPTH < 2 || II < 1 || II > 8 || SIDE_W < 0) begin : g_bad_params
            initial $fatal(1, "ts_shell: IN_W=%0d OUT_W=%0d DEPTH=%0d II=%0d SIDE_W=%0d: expected widths >= 1, DEPTH >= 2, II 1..8, SIDE_W >= 0",
                           IN_W, OUT_W, DEPTH, II, SIDE_W);
        end
    endgenerate

    // ---- phase: the operand register loads in the last cycle of II -----------------------------
    localparam integer LAST_I = II - 1;
    localparam [2:0] LAST = LAST_I[2:0];
    reg  [2:0] phase_q;
    reg        take;  // phase_q == LAST, kept as a flip-flop of its own: it gates the operand register

    always @(posedge clk) begin
        if (rst) begin
            phase_q <= LAST;  // the first vector loads right after reset
            take    <= 1'b1;
        end else begin
            phase_q <= take ? 3'd0 : phase_q + 3'd1;
            take    <= (II == 1) || (!take && phase_q + 3'd1 == LAST);
        end
    end

    // ---- acceptance, the skid, the operand register -----------------------------------------------
    reg             in_ready_q;
    reg             skid_valid_q;
    reg  [IN_W-1:0] skid_q;
    reg  [IN_W-1:0] ops_q;
    wire            accept = in_valid & in_ready_q;
    wire            op_valid = skid_valid_q | accept;
    wire            skid_valid_d = ~take & op_valid;

    always @(posedge clk) begin
        if (rst) skid_valid_q <= 1'b0;
        else skid_valid_q <= skid_valid_d;
    end

    // The skid copies the port whenever it is empty (it only counts when skid_valid_q
    // says so); the operand register loads only with a vector, so X on in_data while
    // in_valid is low never enters the datapath. At II = 1 it loads whatever the port
    // offers, accepted or not (only an accepted vector sets valid_q[1]): acceptance then
    // reaches a few loads, not the register's IN_W enables, which had pulled it away
    // from the credit it also drives.
    wire ops_load = (II == 1) ? in_valid : (take & op_valid);
    always @(posedge clk) begin
        if (!skid_valid_q) skid_q <= in_data;
        if (ops_load) ops_q <= skid_valid_q ? skid_q : in_data;
    end

    // ---- valid bits: valid_q[k] = stage k holds a vector in its first cycle there; stage
    // DEPTH + 1 is the result register -------------------------------------------------------------
    localparam integer STAGES = DEPTH + 1;
    reg [STAGES:1] valid_q;
    reg [OUT_W-1:0] res_q;
    always @(posedge clk) begin
        if (rst) valid_q <= {STAGES{1'b0}};
        else valid_q <= {valid_q[STAGES-1:1], take & op_valid};
    end
    always @(posedge clk) begin
        res_q <= res;  // always: only a valid stage's result is ever pushed
    end
    wire push = valid_q[STAGES];

    // ---- sideband: loaded with the operands, delayed to the result register's edge -----------------
    localparam integer SIDE_BITS = SIDE_W > 0 ? SIDE_W : 1;
    localparam integer WORD_W = OUT_W + SIDE_W;  // a FIFO word: {sideband, result}
    wire [WORD_W-1:0] word_in;
    wire [WORD_W-1:0] word_out;
    generate
        if (SIDE_W > 0) begin : g_side
            reg [SIDE_W-1:0] side_skid_q;
            reg [SIDE_W-1:0] side_ops_q;  // stage 1, beside the operand register
            // stages 2 .. DEPTH, stage k + 2 in bits [k*SIDE_W +: SIDE_W], so the top goes
            // with res (one vector of flip-flops, not a memory: every word moves every cycle)
            localparam integer LINE_W = SIDE_W * (DEPTH - 1);
            reg [LINE_W-1:0] side_line_q;
            reg [SIDE_W-1:0] side_res_q;
            always @(posedge clk) begin
                if (!skid_valid_q) side_skid_q <= in_side;
                if (ops_load) side_ops_q <= skid_valid_q ? side_skid_q : in_side;
                side_res_q <= side_line_q[LINE_W-SIDE_W+:SIDE_W];
            end
            if (LINE_W > SIDE_W) begin : g_line
                always @(posedge clk) side_line_q <= {side_line_q[LINE_W-SIDE_W-1:0], side_ops_q};
            end else begin : g_one
                always @(posedge clk) side_line_q <= side_ops_q;
            end
            assign word_in = {side_res_q, res_q};
            assign out_side = word_out[OUT_W+:SIDE_W];
        end else begin : g_no_side
            // Waiver: without sideband the port is there for a uniform interface only.
            /* verilator lint_off UNUSEDSIGNAL */
            wire unused_side = ^in_side;
            /* verilator lint_on UNUSEDSIGNAL */
            assign word_in = res_q;
            assign out_side = {SIDE_BITS{1'b0}};
        end
    endgenerate
    assign out_data = word_out[OUT_W-1:0];

    wire fifo_credit_valid;
`ifdef FORMAL
    wire [MEM_AW+2:0] f_fifo_words;  // words the FIFO holds (its own count, checked there)
`endif
    // ---- output FIFO ----------------------------------------------------------------------------------
    ts_fifo #(
        .DATA_W   (WORD_W),
        .ADDR_BITS(MEM_AW)
    ) u_fifo (
        .clk      (clk),
        .rst      (rst),
        .push     (push),
        .din      (word_in),
        .out_valid(out_valid),
        .out_ready(out_ready),
        .out_data (word_out),
        .credit_valid(fifo_credit_valid)
`ifdef FORMAL
        , .f_words(f_fifo_words)
`endif
    );
    wire pop = fifo_credit_valid & out_ready;  // = out_valid & out_ready
    // The credit frees a read's slot a cycle late: the FIFO's head and the credit sit at
    // opposite ends of the core, and the read crossing between them in one cycle, into
    // the flags' logic, was the slowest path of the largest cores. Late is safe (the
    // count only overstates what is inside) and IN_FLIGHT allows for it.
    reg pop_q;
    always @(posedge clk) begin
        if (rst) pop_q <= 1'b0;
        else pop_q <= pop;
    end

    // ---- credit: vectors accepted and not yet read never exceed what the FIFO holds -----------------
    // A count, and whether it is at CAP or one below as flip-flops of their own, so that
    // in_ready is a few LUTs from flip-flops and no control net drives more than a few
    // loads (a thermometer of CAP bits put accept and the read on every bit).
    localparam integer USED_W = $clog2(CAP + 1);
    localparam integer CAP_LESS_2 = CAP - 2;
    reg [USED_W-1:0] used_q;  // vectors accepted and not yet freed (read before the last cycle), 0..CAP
    reg full_q;  // used_q == CAP
    reg near_q;  // used_q == CAP - 1
    wire inc = accept & ~pop_q;
    wire dec = pop_q & ~accept;
    wire used_cap_less_2 = used_q == CAP_LESS_2[USED_W-1:0];  // from flip-flops alone
    wire full_d = (full_q & ~dec) | (near_q & inc);
    wire near_d = (full_q & dec) | (near_q & ~inc & ~dec) | (used_cap_less_2 & inc);
    wire ready_d = ~skid_valid_d & ~full_d;
    always @(posedge clk) begin
        if (rst) begin
            used_q         <= {USED_W{1'b0}};
            full_q         <= 1'b0;
            near_q         <= 1'b0;
        end else begin
            if (inc) used_q <= used_q + 1'b1;
            else if (dec) used_q <= used_q - 1'b1;
            full_q         <= full_d;
            near_q         <= near_d;
        end
    end
    always @(posedge clk) begin
        if (rst) in_ready_q <= 1'b0;
        else in_ready_q <= ready_d;
    end

    assign in_ready = in_ready_q;
    assign phase = phase_q;
    assign ops = ops_q;

`ifdef FORMAL
`ifndef TS_FORMAL_LATENCY_BOUND
    // the core's promised latency (tanspace/registry.py, set by tanspace/formal.py); this
    // default is what the shell's structure gives: DEPTH stages, the result register, up to
    // II - 1 cycles in the skid, the FIFO's head
`define TS_FORMAL_LATENCY_BOUND (DEPTH + 1 + II)
`endif
    // ---- formal: the ports' contract (formal/ts_stream_contract.v), and the invariants
    // that tie its count of vectors inside to this shell's state (for k-induction) -------------------
    localparam integer CNT_W = $clog2(CAP + 2);
    wire [CNT_W-1:0] f_inflight;
    wire [`TS_FORMAL_LATENCY_BOUND:1] f_accepted;
    wire f_watching;  // the checker watches one vector, picked by the solver (TS_FORMAL_WATCH)
    wire [CNT_W-1:0] f_watched_ahead;  // its place among the vectors inside (1: the next read)
    wire [SIDE_BITS-1:0] f_watched_side;  // its sideband, as it came in
    ts_stream_contract #(
        .OUT_W       (WORD_W),
        .SIDE_W      (SIDE_W),
        .II          (II),
        .CAPACITY    (CAP),
        .LATENCY     (`TS_FORMAL_LATENCY_BOUND),
        .FIRST_ACCEPT(2)
    ) u_contract (
        .clk(clk), .rst(rst), .in_valid(in_valid), .in_ready(in_ready), .in_side(in_side),
        .out_valid(out_valid), .out_ready(out_ready), .out_data(word_out), .out_side(out_side),
        .inflight(f_inflight), .accepted(f_accepted), .watching(f_watching), .watched_ahead(f_watched_ahead),
        .watched_side(f_watched_side)
    );

    function automatic [CNT_W-1:0] f_ones(input [STAGES-1:0] bits);
        integer k;
        begin
            f_ones = 0;
            for (k = 0; k < STAGES; k = k + 1) f_ones = f_ones + bits[k];
        end
    endfunction
    // stage k marked while one of the II - 1 stages behind it is: two vectors too close
    reg [STAGES:1] f_within_ii;
    integer f_k;
    always @(*) begin
        f_within_ii = {STAGES{1'b0}};
        for (f_k = 1; f_k < II; f_k = f_k + 1) f_within_ii = f_within_ii | (valid_q >> f_k);
    end
    reg f_past = 1'b0;
    always @(posedge clk) f_past <= 1'b1;
    always @(*) begin
        if (f_past && !rst) begin
            // a vector is in exactly one place: the skid, a stage, or the FIFO
            in_one_place : assert (f_inflight == skid_valid_q + f_ones(valid_q) + f_fifo_words);
            // the credit: the vectors inside and the one read last cycle, and its flags
            credit : assert (used_q == f_inflight + pop_q && used_q <= CAP && full_q == (used_q == CAP)
                             && near_q == (used_q == CAP - 1));
            // in_ready only below CAP
            ready_room : assert (!in_ready_q || (!skid_valid_q && !full_q));
            phase_take : assert (take == (phase_q == LAST) && phase_q <= LAST);
            // the operand register loads once every II cycles, so vectors are II stages apart
            spaced : assert ((valid_q & f_within_ii) == 0);
`ifdef TS_FORMAL_SINK_READY
            // a ready sink reads every word the cycle after it arrives
            drained : assert (f_fifo_words <= 1);
`endif
`ifdef TS_FORMAL_LATENCY
            // one vector per cycle: a vector accepted p cycles ago is at stage p, or in the
            // FIFO's head at STAGES + 1 (the checker's history of acceptances, for induction)
            if (II == 1) begin
                at_its_stage : assert (valid_q == f_accepted[STAGES:1]);
                at_the_head : assert (f_fifo_words == f_accepted[STAGES+1]);
            end
`endif
`ifdef TS_FORMAL_SIDEBAND
            // the watched vector's sideband is beside it wherever it is (for induction)
            if (f_watching && f_watched_ahead == f_inflight && skid_valid_q)
                side_in_skid : assert (g_side.side_skid_q == f_watched_side);
            if (f_watching && f_watched_ahead == 1 && f_fifo_words == 1)
                side_at_head : assert (out_side == f_watched_side);
`endif
`ifdef TS_FORMAL_FULL_RATE
            // at full rate an II > 1 core takes a vector into the skid, never straight in:
            // acceptance and the operand register's load alternate
            aligned : assert (II == 1 || !(in_ready_q && take));
`endif
        end
    end
`ifdef TS_FORMAL_SIDEBAND
    // a vector at stage s has the FIFO's words and the valid stages from s up ahead of
    // it (itself included): the watched one's sideband is the line's at s
    genvar f_s;
    generate
        if (SIDE_W > 0) begin : g_f_side
            wire [CNT_W-1:0] ahead_of[1:STAGES+1];  // vectors from stage s on, with the FIFO's
            assign ahead_of[STAGES+1] = f_fifo_words[CNT_W-1:0];
            for (f_s = 1; f_s <= STAGES; f_s = f_s + 1) begin : g_stage
                assign ahead_of[f_s] = ahead_of[f_s+1] + valid_q[f_s];
                wire at = f_watching && valid_q[f_s] && !rst && f_past && ahead_of[f_s] == f_watched_ahead;
                wire [SIDE_W-1:0] held = (f_s == 1) ? g_side.side_ops_q
                                       : (f_s == STAGES) ? g_side.side_res_q
                                       : g_side.side_line_q[(f_s == 1 || f_s == STAGES ? 0 : f_s - 2)*SIDE_W+:SIDE_W];
                always @(*) if (at) assert (held == f_watched_side);  // side_at_stage
            end
        end
    endgenerate
`endif
`endif
endmodule

`default_nettype wire
