`timescale 1ns / 1ps
`default_nettype none
// ts_fifo: first-word-fall-through FIFO whose out_valid and out_data come from flip-flops; every path is short.

// Four parts in order: a memory of 2**ADDR_BITS words (LUT RAM: written at the
// edge, read without a clock, in banks of 16 words), a register behind each bank, a
// register behind the bank multiplexer, and a queue of four places whose head, a
// register, is the output. A word enters the queue straight from the input when
// nothing is ahead of it and the queue has room (no added latency), else it waits in
// the memory. The queue is the head register and a three-place ring.
//
// What limits a plain LUT-RAM FIFO to about 185 MHz at speed grade 6 on an ECP5 is
// the sink's ready reaching the memory's pointers and occupancy (a fanout of tens of
// flip-flops) in one cycle. Here the memory side never looks at out_ready: a read
// is issued, and a word bypasses the memory, only when the queue has room for it
// (and for the reads still on their way) even if nothing is read meanwhile; a read
// takes two cycles to land, so with four places in the queue that still moves one
// word per cycle. Each bank's read address is a flip-flop of its own and its word
// always lands in a register, so no logic sits between a pointer, the memory and a
// register; the bank read is then picked by copies of the bank index, each for a
// few bits, into a register of its own, so neither the multiplexer nor the queue's
// input shares a cycle with the other (in one cycle together they were the slowest
// path of the wide formats' deep FIFOs).
//
// The writer must never push more than 2**ADDR_BITS + 1 words that have not been
// read (tanspace's cores hold a credit: see ts_shell.v). That many always fit: while
// the memory holds a word, the read register or the queue holds one too, or a read
// is issued in that very cycle, so the memory never holds more than 2**ADDR_BITS.
// A word issued in cycle t is in the bank registers in t + 1, in the read register
// in t + 2, and enters the queue at the end of t + 2.
module ts_fifo #(
    // width of one word, bits
    parameter integer DATA_W = 48,
    // the memory holds 2**ADDR_BITS words
    parameter integer ADDR_BITS = 5
) (
    input  wire              clk,
    input  wire              rst,        // synchronous, active high: empty
    input  wire              push,
    input  wire [DATA_W-1:0] din,
    output wire              out_valid,
    input  wire              out_ready,
    output wire [DATA_W-1:0] out_data,
    output wire              credit_valid  // out_valid, for the writer's credit
`ifdef FORMAL
    , output wire [ADDR_BITS+2:0] f_words  // words held (formal only: ts_shell's invariants)
`endif
);
    localparam integer MEM_D = 1 << ADDR_BITS;

    generate
        if (DATA_W < 1 || ADDR_BITS < 1 || ADDR_BITS > 8) begin : g_bad_params
            initial $fatal(1, "ts_fifo: DATA_W=%0d ADDR_BITS=%0d: expected >= 1 and 1..8", DATA_W, ADDR_BITS);
        end
    endgenerate

    // ---- state ------------------------------------------------------------------------------------
    reg [ADDR_BITS-1:0] wptr_q, rptr_q;
    // words the memory holds, and whether that is 0 or 1 as flip-flops of their own: the
    // read decision needs only emptiness, and a count's flags keep each control net's
    // fanout to a few loads (a thermometer of 2**ADDR_BITS bits, one bit per word, put
    // the read decision on every bit: the slowest path of the deep cores)
    localparam integer OCC_W = ADDR_BITS + 1;
    reg [OCC_W-1:0] occ_q;
    reg empty_q, one_q;
    reg rd_valid_q;  // the bank registers hold the word issued last cycle
    reg land_valid_q;  // the read register holds the word issued two cycles ago
    wire [DATA_W-1:0] rd_q;  // the word issued last cycle, picked from the banks' registers
    reg [DATA_W-1:0] land_q;  // the read register
    localparam integer QUEUE = 4;  // places in the queue: the head and a ring of QUEUE - 1
    reg [QUEUE-1:0] v_q;  // thermometer: queue entries held (v_q[k]: more than k)

    // ---- the memory side: flip-flops and push only ----------------------------------------------------
    wire mem_empty = empty_q;
    wire landing = land_valid_q;  // the read register's word enters the queue now
    wire in_flight = rd_valid_q | land_valid_q;
    // room, with no word read meanwhile, for the reads on their way and this one: the
    // entries held now, plus those landing, at most QUEUE - 1
    wire issue = ~mem_empty & ~v_q[3] & ~(v_q[2] & in_flight) & ~(v_q[1] & rd_valid_q & land_valid_q);
    // straight to the queue: nothing waits ahead of the word, and it has room now
    // (mem_empty & ~in_flight & ~v_q[3], a flip-flop computed a cycle ahead below, so
    // that a push's path to the queue and the memory's write is one gate)
    wire bypass_ok;
    wire bypass = push & bypass_ok;
    wire mem_wr = push & ~bypass;
    // a read is issued only from a memory that holds a word
    wire empty_d = (empty_q & ~mem_wr) | (one_q & issue & ~mem_wr);

    localparam [OCC_W-1:0] TWO = 2;
    wire occ_two = occ_q == TWO;  // from flip-flops alone
    always @(posedge clk) begin
        if (rst) begin
            wptr_q     <= {ADDR_BITS{1'b0}};
            rptr_q     <= {ADDR_BITS{1'b0}};
            occ_q      <= {OCC_W{1'b0}};
            empty_q    <= 1'b1;
            one_q      <= 1'b0;
            rd_valid_q <= 1'b0;
            land_valid_q <= 1'b0;
        end else begin
            if (mem_wr) wptr_q <= wptr_q + 1'b1;
            if (issue) rptr_q <= rptr_q + 1'b1;
            if (mem_wr && !issue) occ_q <= occ_q + 1'b1;
            else if (issue && !mem_wr) occ_q <= occ_q - 1'b1;
            empty_q    <= empty_d;
            one_q      <= (empty_q & mem_wr) | (one_q & ~(mem_wr ^ issue)) | (occ_two & issue & ~mem_wr);
            rd_valid_q <= issue;
            land_valid_q <= rd_valid_q;
        end
    end

    // The memory in banks of 16 words (one LUT RAM cell holds 16 x 4 bits), each with
    // its own copy of the read address (kept: Yosys would merge identical copies), so
    // no address bit has to reach every cell of a deep memory.
    localparam integer BANK_AW = (ADDR_BITS < 4) ? ADDR_BITS : 4;
    localparam integer BANKS = MEM_D >> BANK_AW;
    localparam integer BSEL_W = (BANKS > 1) ? ADDR_BITS - BANK_AW : 1;
    wire [BANKS*DATA_W-1:0] bank_rd;
    genvar gb;
    generate
        for (gb = 0; gb < BANKS; gb = gb + 1) begin : g_bank
            reg [DATA_W-1:0] bank[0:(1 << BANK_AW)-1];
            reg [BANK_AW-1:0] raddr_q;
            // written on every push into its bank, kept only when the pointer moves: the
            // write enable is the push flip-flop and the address, not logic fanned out
            wire hit;
            if (BANKS > 1) begin : g_hit
                assign hit = wptr_q[ADDR_BITS-1:BANK_AW] == gb;
            end else begin : g_all
                assign hit = 1'b1;
            end
            always @(posedge clk) begin
                if (push && hit) bank[wptr_q[BANK_AW-1:0]] <= din;
            end
            (* keep *)
            always @(posedge clk) begin
                if (rst) raddr_q <= {BANK_AW{1'b0}};
                else if (issue) raddr_q <= raddr_q + 1'b1;
            end
            assign bank_rd[gb*DATA_W+:DATA_W] = bank[raddr_q];
        end
    endgenerate
    // every bank's word lands in a register of its own; the bank read last cycle is
    // then picked in front of the queue, each group of SEL_G bits by its own copy of the
    // bank index (one select fanned out to every bit was the slowest path in some seeds;
    // picking before the registers puts the memory's read on the path instead)
    localparam integer SEL_G = 12;
    localparam integer SEL_N = (DATA_W + SEL_G - 1) / SEL_G;
    reg [BANKS*DATA_W-1:0] bank_q;
    always @(posedge clk) begin
        bank_q <= bank_rd;  // always: only a landing word is ever used
    end
    genvar gs;
    generate
        for (gs = 0; gs < SEL_N; gs = gs + 1) begin : g_sel
            localparam integer LO = gs * SEL_G;
            localparam integer HI = (LO + SEL_G < DATA_W) ? LO + SEL_G : DATA_W;
            reg [HI-LO-1:0] word;
            if (BANKS > 1) begin : g_bsel
                reg [BSEL_W-1:0] bsel_q;
                (* keep *)  // a copy per group: Yosys merges identical flip-flops unless their process is kept
                always @(posedge clk) bsel_q <= rptr_q[ADDR_BITS-1:BANK_AW];
                always @(*) begin : pick
                    integer bk;
                    word = bank_q[LO+:HI-LO];
                    for (bk = 1; bk < BANKS; bk = bk + 1) if (bsel_q == bk[BSEL_W-1:0]) word = bank_q[bk*DATA_W+LO+:HI-LO];
                end
            end else begin : g_one_bank
                always @(*) word = bank_q[LO+:HI-LO];
            end
            assign rd_q[HI-1:LO] = word;
        end
    endgenerate
    always @(posedge clk) begin
        land_q <= rd_q;  // always: only a landing word is ever used
    end

    // ---- the queue: the head register and a three-place ring behind it -------------------------------
    // An arriving word is written into the ring's tail place whatever happens (it
    // stays there only if the tail moves), so the ring's load enables come from
    // flip-flops alone; only the head register and the small pointers see out_ready.
    wire pop = v_q[0] & out_ready;
    wire arrive = landing | bypass;
    localparam integer RING = QUEUE - 1;
    reg [1:0] ring_head_q, ring_tail_q;  // 0..RING-1
    wire ring_empty = v_q[0] ? ~v_q[1] : 1'b1;  // the ring holds what the head does not
    wire head_free = ~v_q[0] | pop;
    wire head_from_ring = head_free & ~ring_empty;
    wire head_from_arrival = head_free & ring_empty & arrive;
    // entries after this cycle's read; v_q a thermometer, so v_q[k] implies v_q[0] and
    // a read leaves v_q[k + 1]: written as a sum of products (two LUT levels with the
    // arrival below, where the multiplexers' form mapped to three)
    wire [QUEUE-1:0] left = {1'b0, v_q[QUEUE-1:1]} | (v_q & {QUEUE{~out_ready}});
    localparam integer RING_LAST_I = RING - 1;
    localparam [1:0] RING_LAST = RING_LAST_I[1:0];
    function automatic [1:0] ring_next(input [1:0] p);
        ring_next = (p == RING_LAST) ? 2'd0 : p + 2'd1;
    endfunction

    wire [QUEUE-1:0] v_d = left | ({QUEUE{arrive}} & {left[QUEUE-2:0], 1'b1});  // left a thermometer too

    always @(posedge clk) begin
        if (rst) begin
            v_q         <= {QUEUE{1'b0}};
            ring_head_q <= 2'd0;
            ring_tail_q <= 2'd0;
        end else begin
            v_q <= v_d;
            if (head_from_ring) ring_head_q <= ring_next(ring_head_q);
            if (arrive && !head_from_arrival) ring_tail_q <= ring_next(ring_tail_q);
        end
    end

    // One flip-flop per control bit: copies per group of the queue's data (each a kept
    // process, or Yosys merges them) measured no faster than one flip-flop, their shared
    // next-state logic then reaching every copy across the queue.
    reg bypass_ok_q;
    // next cycle: the memory empty, no read on its way (none issued now, none landing
    // then), room in the queue. empty_d & ~issue is empty_q & ~mem_wr (no read is issued
    // from an empty memory, and a memory left empty by a read had one issued), so
    // neither the issue rule nor one_q is in the decision's cone
    wire bypass_ok_d = empty_q & ~mem_wr & ~rd_valid_q & ~v_d[3];
    always @(posedge clk) begin
        if (rst) bypass_ok_q <= 1'b1;
        else bypass_ok_q <= bypass_ok_d;
    end
    assign bypass_ok = bypass_ok_q;

    // The data side, SEL_G bits at a time: the arrival (the landing word or din), the
    // ring, the head. With the queue a thermometer, the ring is empty exactly when
    // v_q[1] is low, and the head is free when it is empty or read (~v_q[0] | out_ready).
    wire [DATA_W-1:0] e0_q;  // the queue's head
    genvar gq;
    generate
        for (gq = 0; gq < SEL_N; gq = gq + 1) begin : g_queue
            localparam integer LO = gq * SEL_G;
            localparam integer HI = (LO + SEL_G < DATA_W) ? LO + SEL_G : DATA_W;
            wire land = land_valid_q;
            wire [HI-LO-1:0] arrival = land ? land_q[HI-1:LO] : din[HI-1:LO];
            wire free = ~v_q[0] | out_ready;
            wire from_ring = free & v_q[1];
            wire bypass_g = push & bypass_ok_q;
            wire from_arrival = free & ~v_q[1] & (land | bypass_g);
            reg [HI-LO-1:0] ring_q[0:RING-1];
            reg [HI-LO-1:0] head_q;
            always @(posedge clk) begin
                if (land || bypass_g) ring_q[ring_tail_q] <= arrival;
                if (from_ring) head_q <= ring_q[ring_head_q];
                else if (from_arrival) head_q <= arrival;
            end
            assign e0_q[HI-1:LO] = head_q;
        end
    endgenerate

    assign out_valid = v_q[0];
    assign out_data = e0_q;
    assign credit_valid = v_q[0];

`ifdef FORMAL
    // ---- formal: words pushed and not read, against where the FIFO keeps them --------------------
    reg [ADDR_BITS+2:0] f_words_q = 0;
    always @(posedge clk) begin
        if (rst) f_words_q <= 0;
        else f_words_q <= f_words_q + push - pop;
    end
    assign f_words = f_words_q;
    // words in the memory: the rest are in the read register and the queue
    wire [ADDR_BITS+2:0] f_mem = f_words_q - rd_valid_q - land_valid_q - v_q[0] - v_q[1] - v_q[2] - v_q[3];
    wire [ADDR_BITS-1:0] f_ptr_diff = wptr_q - rptr_q;
    // words in the ring, what the queue holds beyond its head, modulo RING (a full ring's
    // tail is back at its head)
    wire [1:0] f_ring = (ring_tail_q >= ring_head_q) ? ring_tail_q - ring_head_q : ring_tail_q + 2'd3 - ring_head_q;
    reg f_past = 1'b0;
    always @(posedge clk) f_past <= 1'b1;
    always @(*) begin
        if (f_past && !rst) begin
            queue : assert (v_q == 4'b0000 || v_q == 4'b0001 || v_q == 4'b0011 || v_q == 4'b0111 || v_q == 4'b1111);
            words : assert (f_mem <= MEM_D
                            && f_words_q >= rd_valid_q + land_valid_q + v_q[0] + v_q[1] + v_q[2] + v_q[3]);
            ring : assert (ring_head_q < RING && ring_tail_q < RING
                           && f_ring == (v_q[3] ? 2'd0 : v_q[1] + v_q[2]));
            // the issue rule: every word on its way has a place in the queue
            room : assert (v_q[0] + v_q[1] + v_q[2] + v_q[3] + rd_valid_q + land_valid_q <= QUEUE);
            occupancy : assert ({2'b00, occ_q} == f_mem && f_ptr_diff == f_mem[ADDR_BITS-1:0]);
            flags : assert (empty_q == (occ_q == 0) && one_q == (occ_q == 1));
            // the bypass's flip-flop is what it stands for
            bypass_flag : assert (bypass_ok_q == (empty_q & ~rd_valid_q & ~land_valid_q & ~v_q[3]));
        end
    end
`endif
endmodule

`default_nettype wire
