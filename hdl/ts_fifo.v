`timescale 1ns / 1ps
`default_nettype none
// ts_fifo: first-word-fall-through FIFO whose out_valid and out_data come from flip-flops; every path is short.

// Three parts in order: a memory of 2**ADDR_BITS words (LUT RAM: written at the
// edge, read without a clock), a read register behind it, and a two-entry queue of
// registers whose head is the output. A word enters the queue straight from the
// input when nothing is ahead of it (no added latency), else it waits in the memory.
// The memory's read address is a flip-flop and its word always lands in the read
// register: no logic sits between the pointer, the memory and a register, which is
// what limits a plain LUT-RAM FIFO to about 210 MHz at speed grade 6 on an ECP5.
//
// The writer must never push more than 2**ADDR_BITS + 1 words that have not been
// read (tanspace's cores hold a credit: see ts_shell.v). That many always fit: while
// the memory holds a word, the read register or the queue holds one too (a read is
// issued whenever the queue will have room), so the memory never holds more than
// 2**ADDR_BITS.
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
    output wire [DATA_W-1:0] out_data
);
    localparam integer MEM_D = 1 << ADDR_BITS;

    generate
        if (DATA_W < 1 || ADDR_BITS < 1 || ADDR_BITS > 8) begin : g_bad_params
            initial $fatal(1, "ts_fifo: DATA_W=%0d ADDR_BITS=%0d: expected >= 1 and 1..8", DATA_W, ADDR_BITS);
        end
    endgenerate

    // ---- state ------------------------------------------------------------------------------------
    reg [DATA_W-1:0] mem[0:MEM_D-1];
    reg [ADDR_BITS-1:0] wptr_q, rptr_q;
    reg [MEM_D-1:0] occ_q;  // thermometer: bit k set when the memory holds more than k words
    reg rd_valid_q;  // the read register holds the word read last cycle
    reg [DATA_W-1:0] rd_q;
    reg head_valid_q, tail_valid_q;
    reg [DATA_W-1:0] head_q, tail_q;

    // ---- this cycle -------------------------------------------------------------------------------
    wire pop = head_valid_q & out_ready;
    wire queue_full = head_valid_q & tail_valid_q;
    // the queue after this cycle's pop, before any arrival: 0, 1 or 2 entries
    wire left_empty = ~head_valid_q | (pop & ~tail_valid_q);
    wire left_two = queue_full & ~pop;
    wire landing = rd_valid_q;  // a word from the memory enters the queue
    wire mem_empty = ~occ_q[0];
    // straight to the queue: nothing waits ahead of the word, and there is room
    wire bypass = push & mem_empty & ~rd_valid_q & ~left_two;
    wire mem_wr = push & ~bypass;
    // read the memory when its word will find room next cycle: the queue holds at most
    // one entry after this cycle's arrivals
    wire issue = ~mem_empty & (left_empty | (~left_two & ~landing));
    wire arrive = landing | bypass;
    wire [DATA_W-1:0] arrival = landing ? rd_q : din;

    always @(posedge clk) begin
        if (rst) begin
            wptr_q       <= {ADDR_BITS{1'b0}};
            rptr_q       <= {ADDR_BITS{1'b0}};
            occ_q        <= {MEM_D{1'b0}};
            rd_valid_q   <= 1'b0;
            head_valid_q <= 1'b0;
            tail_valid_q <= 1'b0;
        end else begin
            if (mem_wr) wptr_q <= wptr_q + 1'b1;
            if (issue) rptr_q <= rptr_q + 1'b1;
            if (mem_wr && !issue) occ_q <= {occ_q[MEM_D-2:0], 1'b1};
            else if (issue && !mem_wr) occ_q <= {1'b0, occ_q[MEM_D-1:1]};
            rd_valid_q <= issue;
            head_valid_q <= ~left_empty | arrive;
            tail_valid_q <= left_two | (~left_empty & arrive);
        end
    end

    always @(posedge clk) begin
        // written on every push, kept only when the pointer moves: the write enable is
        // the push flip-flop itself, not logic fanned out to every memory cell
        if (push) mem[wptr_q] <= din;
        rd_q <= mem[rptr_q];  // always: only a landing word is ever used
        if (left_empty) head_q <= arrival;
        else if (pop) head_q <= tail_q;
        if (~left_empty && !left_two) tail_q <= arrival;
    end

    assign out_valid = head_valid_q;
    assign out_data = head_q;
endmodule

`default_nettype wire
