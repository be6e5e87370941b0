`timescale 1ns / 1ps
`default_nettype none
// ts_formats: a core's format check, against the limits the registry generates; it holds no logic.

// Every core instantiates it once with its formats and `TS_LIMITS_<TOP> (written by
// make from tanspace/registry.py into the generated include, so the RTL and the CLI
// refuse the same specs): an illegal combination stops the simulation at time 0
// with one line naming the core, the values and the legal ranges.
module ts_formats #(
    // the core's name, for the message
    parameter CORE = "core",
    // the core's component width W and guard bits G
    parameter integer W = 16,
    parameter integer G = 2,
    // the legal ranges of W and G, inclusive
    parameter integer W_MIN = 8,
    parameter integer W_MAX = 24,
    parameter integer G_MIN = 0,
    parameter integer G_MAX = 22,
    // the A_R ROM word's width and integer bits; 0: the core has no A_R ROM
    parameter integer ROM_WORD_BITS = 0,
    parameter integer ROM_INT_BITS = 0,
    // the widest A_R word the core takes; 0: no limit of its own
    parameter integer ROM_WORD_MAX = 0
);
    generate
        if (W < W_MIN || W > W_MAX || G < G_MIN || G > G_MAX) begin : g_bad_width
            initial $fatal(1, "%0s: W=%0d G=%0d: expected W %0d..%0d, G %0d..%0d", CORE, W, G, W_MIN, W_MAX, G_MIN, G_MAX);
        end
        if (ROM_WORD_BITS != 0 && (ROM_INT_BITS < 1 || ROM_INT_BITS >= ROM_WORD_BITS)) begin : g_bad_rom
            initial $fatal(1, "%0s: ROM_WORD_BITS=%0d ROM_INT_BITS=%0d: expected 1 <= ROM_INT_BITS < ROM_WORD_BITS",
                           CORE, ROM_WORD_BITS, ROM_INT_BITS);
        end
        if (ROM_WORD_MAX != 0 && ROM_WORD_BITS > ROM_WORD_MAX) begin : g_bad_rom_word
            initial $fatal(1, "%0s: ROM_WORD_BITS=%0d: expected at most %0d", CORE, ROM_WORD_BITS, ROM_WORD_MAX);
        end
    endgenerate
endmodule
