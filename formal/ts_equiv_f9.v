`timescale 1ns / 1ps
`default_nettype none
// ts_equiv_f9: fig2, fig2_ii2 and pipe fed the same input stream give the same output stream (bounded check).

// The stream is N_VEC vectors the solver chooses (anyconst); each core takes them in
// order at its own pace, with its own in_valid gaps and out_ready backpressure (both
// free), after one reset cycle. Each core's k-th output is kept; wherever two cores
// have produced their k-th output, the words must be equal. Data and timing are
// both free, so this covers every schedule that fits in the checked depth.
module ts_equiv_f9 #(
    // the format, sQ1.(W-2) components; the others as the cores take them (ts_core.vh)
    parameter integer W = 8,
    parameter integer G = 1,
    parameter integer ROM_ADDR_BITS = 6,
    parameter integer ROM_WORD_BITS = 10,
    parameter integer ROM_INT_BITS = 5,
    parameter ROM_FILE = "ar.hex",
    // vectors in the stream
    parameter integer N_VEC = 2,
    // 1: every source offers at once and every sink is ready (the solver picks the data
    // only); 0: gaps and backpressure are free too
    parameter integer FULL_RATE = 1
) (
    input wire clk
);
    localparam integer IN_W = 6 * W;
    localparam integer OUT_W = 3 * W;
    localparam integer CORES = 3;  // 0 fig2, 1 fig2_ii2, 2 pipe
    localparam integer IDX_W = $clog2(N_VEC + 1);

    (* anyconst *) wire [N_VEC*IN_W-1:0] stream;
    (* anyseq *) wire [CORES-1:0] offer;  // each core's source offers its next vector
    (* anyseq *) wire [CORES-1:0] ready;  // each core's sink

    reg rst = 1'b1;
    always @(posedge clk) rst <= 1'b0;

    wire [CORES-1:0] in_valid, in_ready, out_valid;
    wire [CORES*IN_W-1:0] in_data;
    wire [CORES*OUT_W-1:0] out_data;

    genvar c;
    generate
        for (c = 0; c < CORES; c = c + 1) begin : g_src
            reg [IDX_W-1:0] sent_q, got_q;  // vectors taken, outputs read
            reg [N_VEC*OUT_W-1:0] outs_q;  // the outputs read, in order
            wire [IDX_W-1:0] next = (sent_q < N_VEC) ? sent_q : 0;
            wire read = out_valid[c] && (ready[c] || FULL_RATE != 0);
            assign in_valid[c] = (FULL_RATE != 0 || offer[c]) && sent_q < N_VEC;
            assign in_data[c*IN_W+:IN_W] = stream[next*IN_W+:IN_W];
            always @(posedge clk) begin
                if (rst) begin
                    sent_q <= 0;
                    got_q <= 0;
                end else begin
                    if (in_valid[c] && in_ready[c]) sent_q <= sent_q + 1'b1;
                    if (read) begin
                        if (got_q < N_VEC) outs_q[got_q*OUT_W+:OUT_W] <= out_data[c*OUT_W+:OUT_W];
                        got_q <= got_q + 1'b1;
                    end
                end
            end
        end
    endgenerate

`define TS_EQUIV_CORE(MOD, INST, C) \
    MOD #(.W(W), .G(G), .ROM_ADDR_BITS(ROM_ADDR_BITS), .ROM_WORD_BITS(ROM_WORD_BITS), .ROM_INT_BITS(ROM_INT_BITS), \
          .ROM_FILE(ROM_FILE)) INST ( \
        .clk(clk), .rst(rst), .in_valid(in_valid[C]), .in_ready(in_ready[C]), .in_data(in_data[C*IN_W+:IN_W]), \
        .out_valid(out_valid[C]), .out_ready(ready[C] || FULL_RATE != 0), .out_data(out_data[C*OUT_W+:OUT_W]))
    `TS_EQUIV_CORE(f9_fig2, u_fig2, 0);
    `TS_EQUIV_CORE(f9_fig2_ii2, u_fig2_ii2, 1);
    `TS_EQUIV_CORE(f9_pipe, u_pipe, 2);

`ifdef FORMAL
    integer k;
    always @(*) begin
        if (!rst) begin
            for (k = 0; k < N_VEC; k = k + 1) begin
                if (g_src[0].got_q > k && g_src[2].got_q > k)
                    assert (g_src[0].outs_q[k*OUT_W+:OUT_W] == g_src[2].outs_q[k*OUT_W+:OUT_W]);
                if (g_src[1].got_q > k && g_src[2].got_q > k)
                    assert (g_src[1].outs_q[k*OUT_W+:OUT_W] == g_src[2].outs_q[k*OUT_W+:OUT_W]);
            end
            // nothing comes out that did not go in
            no_extra : assert (g_src[0].got_q <= g_src[0].sent_q && g_src[1].got_q <= g_src[1].sent_q
                               && g_src[2].got_q <= g_src[2].sent_q);
        end
    end
    // the checked depth takes a whole stream through every core
    always @(*) cover (!rst && g_src[0].got_q == N_VEC && g_src[1].got_q == N_VEC && g_src[2].got_q == N_VEC);
`endif
endmodule

`default_nettype wire
