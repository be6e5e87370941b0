`timescale 1ns / 1ps
`default_nettype none
// ts_batch_tb: plays a binary stimulus file ($fread) through one datapath and dumps every output with $writememh.

// The batch path (tanspace/sim/batch.py): no Python per vector. The stimulus is binary,
// ceil(IN_W / 8) bytes a vector, most significant first, as $fread fills a memory; the
// outputs are $writememh lines. Idle gaps and backpressure come from $random with a
// seed, so they are reproducible per simulator.
//
// Under Verilator, its C++ harness (ts_batch_main.cpp) drives the clock and does the
// file work through DPI: Verilator's $fread (a locked read per byte), $writememh and
// --timing scheduler took most of a run's time, more than the datapath's evaluation.
//
// Plusargs: +stim=FILE +out=FILE +n=COUNT [+gap=PERCENT] [+bp=PERCENT] [+seed=N]
//           [+timeout=CYCLES without progress]
// It prints one line, parsed by tanspace/sim/batch.py:
//   BATCH in=<accepted> out=<outputs> extra=<outputs beyond n> cycles=<cycles> first_in=<cycle> first_out=<cycle>
// Inputs and outputs match one to one, in order, by position in the two files.
// After the n-th output it watches DRAIN more cycles for stray outputs.
`ifdef VERILATOR
module ts_batch_tb (
    input wire clk
);
`else
module ts_batch_tb;
`endif
    // bits of one input vector on the stream (components and flag bits)
    parameter integer IN_W = 96;
    // bits of one output vector
    parameter integer OUT_W = 48;
    // the most vectors one run holds (tanspace/sim/batch.py splits larger files)
    parameter integer MAX_VECTORS = 1 << 20;

    localparam integer DRAIN = 64;
    // cycles of reset before the first vector
    localparam integer RESET_CYCLES = 3;
    localparam integer IN_BYTES = (IN_W + 7) / 8;

`ifndef VERILATOR
    reg clk = 1'b0;
    always #5 clk = ~clk;
`endif
    reg rst;
    integer reset_count;
    reg              in_valid;
    reg  [ IN_W-1:0] in_data;
    wire             in_ready;
    wire             out_valid;
    reg              out_ready;
    wire [OUT_W-1:0] out_data;

    // the core under test, with its parameters, or its gate-level netlist: a wrapper
    // that tanspace/sim/batch.py generates from the registry per build
    ts_batch_dut dut (
        .clk      (clk),
        .rst      (rst),
        .in_valid (in_valid),
        .in_ready (in_ready),
        .in_data  (in_data),
        .out_valid(out_valid),
        .out_ready(out_ready),
        .out_data (out_data)
    );

    reg [ IN_W-1:0] stim[0:MAX_VECTORS-1];
    reg [OUT_W-1:0] res [0:MAX_VECTORS-1];

    reg [8*1024-1:0] stim_file, out_file;
    integer n, gap_pct, bp_pct, timeout;
    // Waiver: $random(seed) reads and updates it; Verilator counts it as written only.
    /* verilator lint_off UNUSEDSIGNAL */
    integer seed;
    /* verilator lint_on UNUSEDSIGNAL */
    integer sent, got, extra, cycles, stale, drain, first_in, first_out;
    integer stim_bytes, i;
`ifdef VERILATOR
    // ts_batch_main.cpp: the stimulus file read whole, a word at a time out of it; the
    // outputs collected and written as $writememh would
    import "DPI-C" function int ts_batch_load(input string path, input int count, input int in_bits, input int out_bits);
    import "DPI-C" function void ts_batch_word(input int index, output bit [IN_W-1:0] word);
    import "DPI-C" function void ts_batch_put(input int index, input bit [OUT_W-1:0] word);
    import "DPI-C" function int ts_batch_save(input string path, input int count);
`else
    integer stim_fd;
`endif

    initial begin
        // these hold before the first clock edge
        rst = 1'b1;
        reset_count = 0;
        in_valid = 1'b0;
        in_data = {IN_W{1'b0}};
        out_ready = 1'b0;
        if (!$value$plusargs("stim=%s", stim_file) || !$value$plusargs("out=%s", out_file)
            || !$value$plusargs("n=%d", n)) begin
            $display("BATCH error: need +stim=FILE +out=FILE +n=COUNT");
            $finish;
        end
        if (n < 1 || n > MAX_VECTORS) begin
            $display("BATCH error: n=%0d: expected 1..%0d", n, MAX_VECTORS);
            $finish;
        end
        if (!$value$plusargs("gap=%d", gap_pct)) gap_pct = 0;
        if (!$value$plusargs("bp=%d", bp_pct)) bp_pct = 0;
        if (!$value$plusargs("seed=%d", seed)) seed = 1;
        if (!$value$plusargs("timeout=%d", timeout)) timeout = 10000;
`ifdef VERILATOR
        stim_bytes = ts_batch_load(stim_file, n, IN_W, OUT_W);
        if (stim_bytes == n * IN_BYTES) for (i = 0; i < n; i = i + 1) ts_batch_word(i, stim[i]);
`else
        stim_fd = $fopen(stim_file, "rb");
        stim_bytes = stim_fd == 0 ? -1 : $fread(stim, stim_fd, 0, n);
        if (stim_fd != 0) $fclose(stim_fd);
`endif
        if (stim_bytes < 0) begin
            $display("BATCH error: cannot open the stimulus %0s", stim_file);
            $finish;
        end
        if (stim_bytes != n * IN_BYTES) begin
            $display("BATCH error: the stimulus holds %0d bytes, expected %0d vectors of %0d", stim_bytes, n,
                     IN_BYTES);
            $finish;
        end
        sent = 0;
        got = 0;
        extra = 0;
        drain = 0;
        cycles = 0;
        stale = 0;
        first_in = -1;
        first_out = -1;
    end

    // reset is released with the RESET_CYCLES-th edge's other updates, as a clocked reset would be
    always @(posedge clk) begin
        if (rst) begin
            reset_count <= reset_count + 1;
            if (reset_count == RESET_CYCLES - 1) rst <= 1'b0;
        end
    end

    // One process samples the handshakes (registers read before this edge's
    // updates) and sets the next inputs with nonblocking assignments.
    always @(posedge clk) begin
        if (!rst) begin
            cycles <= cycles + 1;
            stale  <= stale + 1;
            if (in_valid && in_ready) begin
                sent <= sent + 1;
                if (first_in < 0) first_in <= cycles;
            end
            if (out_valid && out_ready) begin
                if (got < n) begin
                    res[got] <= out_data;
                    got <= got + 1;
                end else begin
                    extra <= extra + 1;
                end
                stale <= 0;
                if (first_out < 0) first_out <= cycles;
            end
            if (got == n) drain <= drain + 1;
            // valid stays up, data unchanged, until the vector is taken
            if (!(in_valid && !in_ready)) begin
                if (sent + (in_valid ? 1 : 0) < n && (gap_pct == 0 || ($unsigned($random(seed)) % 100) >= gap_pct)) begin
                    in_valid <= 1'b1;
                    in_data  <= stim[sent+(in_valid ? 1 : 0)];
                end else begin
                    in_valid <= 1'b0;
                end
            end
            out_ready <= bp_pct == 0 || ($unsigned($random(seed)) % 100) >= bp_pct;
            if (drain == DRAIN || stale > timeout) begin
`ifdef VERILATOR
                for (i = 0; i < got; i = i + 1) ts_batch_put(i, res[i]);
                if (got > 0 && ts_batch_save(out_file, got) != got)
                    $display("BATCH error: cannot write the outputs to %0s", out_file);
`else
                if (got > 0) $writememh(out_file, res, 0, got - 1);
`endif
                $display("BATCH in=%0d out=%0d extra=%0d cycles=%0d first_in=%0d first_out=%0d", sent, got, extra,
                         cycles - drain, first_in, first_out);
                $finish;
            end
        end
    end
endmodule

`default_nettype wire
