// ts_batch_main: the C++ harness of ts_batch_tb.v under Verilator: the clock, and the
// stimulus and output files through DPI.
//
// Built by tanspace/sim/batch.py without --timing: the harness toggles the clock and
// evaluates until $finish. The stimulus file is read whole (ceil(in_bits / 8) bytes a
// vector, most significant first, as $fread would fill the memory) and the outputs
// written in one go as $writememh lines (ceil(out_bits / 4) hex digits, most
// significant first). Verilator's own $fread reads a byte per call under a lock, and
// its --timing scheduler allocates per edge: together they took most of a run's time.

#include <cstdint>
#include <cstdio>
#include <memory>
#include <vector>

#include "Vts_batch_tb.h"
#include "svdpi.h"
#include "verilated.h"

namespace {
std::vector<unsigned char> stim;  // the stimulus file's bytes
int in_bytes = 0;
std::vector<uint32_t> results;  // the outputs, out_words 32-bit words each, least significant first
int out_bits = 0;
int out_words = 0;

constexpr int word_bits = 32;
constexpr uint64_t half_period = 5000;  // in the testbench's time precision (1 ps): a 10 ns clock, as under Icarus
}  // namespace

// Read count vectors of in_bits each; return the bytes read (-1: cannot open).
extern "C" int ts_batch_load(const char* path, int count, int in_bits, int out_bits_) {
    in_bytes = (in_bits + 7) / 8;
    out_bits = out_bits_;
    out_words = (out_bits + word_bits - 1) / word_bits;
    results.assign(static_cast<size_t>(count) * out_words, 0);
    std::FILE* f = std::fopen(path, "rb");
    if (!f) return -1;
    stim.assign(static_cast<size_t>(count) * in_bytes, 0);
    const size_t got = std::fread(stim.data(), 1, stim.size(), f);
    const bool more = std::fgetc(f) != EOF;  // a longer file is not the stimulus asked for
    std::fclose(f);
    return static_cast<int>(got) + (more ? 1 : 0);
}

// Vector index as an svBitVecVal word (32-bit parts, least significant first).
extern "C" void ts_batch_word(int index, svBitVecVal* word) {
    const unsigned char* p = stim.data() + static_cast<size_t>(index) * in_bytes;
    for (int k = 0; k < (in_bytes + 3) / 4; k++) word[k] = 0;
    for (int b = 0; b < in_bytes; b++) {
        const int bit = 8 * (in_bytes - 1 - b);  // the file's first byte is the most significant
        word[bit / word_bits] |= static_cast<uint32_t>(p[b]) << (bit % word_bits);
    }
}

extern "C" void ts_batch_put(int index, const svBitVecVal* word) {
    const size_t at = static_cast<size_t>(index) * out_words;
    if (at + out_words > results.size()) return;  // beyond count: the testbench counts those as extra
    for (int k = 0; k < out_words; k++) results[at + k] = word[k];
}

// Write the first count outputs; return count, or -1 when the file cannot be written.
extern "C" int ts_batch_save(const char* path, int count) {
    static const char hex[] = "0123456789abcdef";
    const int digits = (out_bits + 3) / 4;
    std::vector<char> text(static_cast<size_t>(count) * (digits + 1));
    char* c = text.data();
    for (int i = 0; i < count; i++) {
        const uint32_t* w = results.data() + static_cast<size_t>(i) * out_words;
        for (int d = digits - 1; d >= 0; d--) {
            const int bit = 4 * d;
            *c++ = hex[(w[bit / word_bits] >> (bit % word_bits)) & 0xF];
        }
        *c++ = '\n';
    }
    std::FILE* f = std::fopen(path, "wb");
    if (!f) return -1;
    const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
    return std::fclose(f) == 0 && ok ? count : -1;
}

int main(int argc, char** argv) {
    const auto context = std::make_unique<VerilatedContext>();
    context->commandArgs(argc, argv);
    const auto top = std::make_unique<Vts_batch_tb>(context.get(), "TOP");
    top->clk = 0;
    top->eval();  // the initial blocks, before the first edge
    while (!context->gotFinish()) {
        context->timeInc(half_period);
        top->clk = !top->clk;
        top->eval();
    }
    top->final();
    return 0;
}
