`timescale 1ns / 1ps
`default_nettype none
// ts_rom: a synchronous-read ROM, with or without the block RAM's output register; image by $readmemh.

`include "ts_lat.vh"

// The image is made by `make` from model/spec.py (python -m tanspace.model.rom); it is
// never edited by hand. In simulation ROM_FILE is read with $readmemh. Synthesised for
// ECP5 (TS_ECP5 defined) the ROM is a DP16KD instantiated here, its INITVALs taken from
// INIT (the same image as one vector, which tanspace.synth reads from ROM_FILE): Yosys's
// inferred block RAM never uses the output register, and without it the RAM's
// clock-to-out alone (5.6 ns at speed grade 6) is longer than a 200 MHz cycle.
//
// OUTREG = 1: address register, then output register: data_q = mem[addr] `TS_ROM_LAT
// cycles after addr, both registers enabled by en. OUTREG = 0: one cycle (address register only).
module ts_rom #(
    // address bits: the ROM holds 2**ADDR_BITS words
    parameter integer ADDR_BITS = 10,
    // bits per word
    parameter integer WORD_BITS = 18,
    // 1: the block RAM's output register follows its array (2 cycles); 0: 1 cycle
    parameter integer OUTREG = 1,
    // $readmemh image (simulation): a comment line, then one hex word per line
    parameter ROM_FILE = "rom.hex",
    // the image as one vector, word k in bits [k*WORD_BITS +: WORD_BITS] (ECP5 synthesis only)
    // Waiver: simulation reads ROM_FILE instead.
    /* verilator lint_off UNUSEDPARAM */
    parameter [(1 << ADDR_BITS) * WORD_BITS - 1:0] INIT = 0
    /* verilator lint_on UNUSEDPARAM */
) (
    input  wire                 clk,
    input  wire                 en,      // the ROM's registers load
    input  wire [ADDR_BITS-1:0] addr,
    output wire [WORD_BITS-1:0] data_q
);
    localparam integer DEPTH = 1 << ADDR_BITS;

    generate
        if (ADDR_BITS < 1 || ADDR_BITS > 16 || WORD_BITS < 1 || (OUTREG != 0 && OUTREG != 1)) begin : g_bad_params
            initial $fatal(1, "ts_rom: ADDR_BITS=%0d WORD_BITS=%0d OUTREG=%0d: expected 1..16, >= 1, 0 or 1",
                           ADDR_BITS, WORD_BITS, OUTREG);
        end
        if (`TS_ROM_LAT != 2) begin : g_bad_latency
            initial $fatal(1, "ts_rom: `TS_ROM_LAT=%0d, but the ROM has an address and an output register (2)", `TS_ROM_LAT);
        end
    endgenerate

`ifdef TS_ECP5
    // ---- ECP5: DP16KD blocks side by side, each holding MODE_W bits of every word ----------------
    // 1024 x 18 (ADDR_BITS <= 10) or 2048 x 9 (11) per block; the address sits above
    // the block's ADDR_LSB byte-lane bits.
    localparam integer MODE_W = (ADDR_BITS <= 10) ? 18 : 9;
    localparam integer ADDR_LSB = (ADDR_BITS <= 10) ? 4 : 3;
    localparam integer BLOCKS = (WORD_BITS + MODE_W - 1) / MODE_W;
    localparam integer WORDS_PER_ROW = 320 / 20 * 18 / MODE_W;  // an INITVAL row: 16 slots of 20 bits, 18 used

    if (ADDR_BITS > 11) begin : g_too_deep
        initial $fatal(1, "ts_rom: ADDR_BITS=%0d: the ECP5 mapping covers up to 2048 words (one DP16KD per 9 bits)", ADDR_BITS);
    end
    if (INIT == 0) begin : g_no_init
        initial $fatal(1, "ts_rom: INIT is empty: ECP5 synthesis takes the image as a parameter (tanspace.synth sets it from %0s)",
                       ROM_FILE);
    end

    // INITVAL row r of block b: slot s (20 bits) holds 18 bits, words s*18/MODE_W.. in order.
    // Whole slices, not bit by bit: Yosys evaluates this 64 times per block.
    localparam integer TOTAL = DEPTH * WORD_BITS;
    localparam [TOTAL+MODE_W-1:0] INIT_PAD = {{MODE_W{1'b0}}, INIT};  // a slice past the end reads zeros
    // Waiver: the integers here index rows of 320 bits; their upper bits are never set.
    /* verilator lint_off UNUSEDSIGNAL */
    function automatic [319:0] initval(input integer b, input integer r);
        integer k, word, pos, have;
        reg [MODE_W-1:0] slice;
        begin
            initval = 320'd0;
            have = (WORD_BITS - b * MODE_W < MODE_W) ? WORD_BITS - b * MODE_W : MODE_W;  // block b's bits of a word
            for (k = 0; k < WORDS_PER_ROW; k = k + 1) begin
                word = r * WORDS_PER_ROW + k;
                pos = (k * MODE_W / 18) * 20 + (k * MODE_W) % 18;
                if (word < DEPTH) begin
                    slice = INIT_PAD[word*WORD_BITS+b*MODE_W+:MODE_W] & ~({MODE_W{1'b1}} << have);
                    initval[pos+:MODE_W] = slice;
                end
            end
        end
    endfunction
    /* verilator lint_on UNUSEDSIGNAL */
    wire [13:0] pin_addr = {{(14 - ADDR_LSB - ADDR_BITS) {1'b0}}, addr, {ADDR_LSB{1'b0}}};
    // Waiver: a word that is not a whole number of blocks leaves the last block's top bits unread.
    /* verilator lint_off UNUSEDSIGNAL */
    wire [BLOCKS*MODE_W-1:0] wide_q;
    /* verilator lint_on UNUSEDSIGNAL */
    genvar gb;
    for (gb = 0; gb < BLOCKS; gb = gb + 1) begin : g_block
        // Waiver: a 9-bit port drives only DOA[8:0].
        /* verilator lint_off UNUSEDSIGNAL */
        wire [17:0] doa;
        /* verilator lint_on UNUSEDSIGNAL */
        DP16KD #(
            .DATA_WIDTH_A(MODE_W), .DATA_WIDTH_B(MODE_W),
            .REGMODE_A((OUTREG != 0) ? "OUTREG" : "NOREG"), .REGMODE_B("NOREG"),
            .RESETMODE("SYNC"), .ASYNC_RESET_RELEASE("SYNC"), .CSDECODE_A("0b000"), .CSDECODE_B("0b000"),
            .WRITEMODE_A("NORMAL"), .WRITEMODE_B("NORMAL"), .GSR("DISABLED"),
            .INITVAL_00(initval(gb, 'h00)), .INITVAL_01(initval(gb, 'h01)), .INITVAL_02(initval(gb, 'h02)),
            .INITVAL_03(initval(gb, 'h03)), .INITVAL_04(initval(gb, 'h04)), .INITVAL_05(initval(gb, 'h05)),
            .INITVAL_06(initval(gb, 'h06)), .INITVAL_07(initval(gb, 'h07)), .INITVAL_08(initval(gb, 'h08)),
            .INITVAL_09(initval(gb, 'h09)), .INITVAL_0A(initval(gb, 'h0a)), .INITVAL_0B(initval(gb, 'h0b)),
            .INITVAL_0C(initval(gb, 'h0c)), .INITVAL_0D(initval(gb, 'h0d)), .INITVAL_0E(initval(gb, 'h0e)),
            .INITVAL_0F(initval(gb, 'h0f)), .INITVAL_10(initval(gb, 'h10)), .INITVAL_11(initval(gb, 'h11)),
            .INITVAL_12(initval(gb, 'h12)), .INITVAL_13(initval(gb, 'h13)), .INITVAL_14(initval(gb, 'h14)),
            .INITVAL_15(initval(gb, 'h15)), .INITVAL_16(initval(gb, 'h16)), .INITVAL_17(initval(gb, 'h17)),
            .INITVAL_18(initval(gb, 'h18)), .INITVAL_19(initval(gb, 'h19)), .INITVAL_1A(initval(gb, 'h1a)),
            .INITVAL_1B(initval(gb, 'h1b)), .INITVAL_1C(initval(gb, 'h1c)), .INITVAL_1D(initval(gb, 'h1d)),
            .INITVAL_1E(initval(gb, 'h1e)), .INITVAL_1F(initval(gb, 'h1f)), .INITVAL_20(initval(gb, 'h20)),
            .INITVAL_21(initval(gb, 'h21)), .INITVAL_22(initval(gb, 'h22)), .INITVAL_23(initval(gb, 'h23)),
            .INITVAL_24(initval(gb, 'h24)), .INITVAL_25(initval(gb, 'h25)), .INITVAL_26(initval(gb, 'h26)),
            .INITVAL_27(initval(gb, 'h27)), .INITVAL_28(initval(gb, 'h28)), .INITVAL_29(initval(gb, 'h29)),
            .INITVAL_2A(initval(gb, 'h2a)), .INITVAL_2B(initval(gb, 'h2b)), .INITVAL_2C(initval(gb, 'h2c)),
            .INITVAL_2D(initval(gb, 'h2d)), .INITVAL_2E(initval(gb, 'h2e)), .INITVAL_2F(initval(gb, 'h2f)),
            .INITVAL_30(initval(gb, 'h30)), .INITVAL_31(initval(gb, 'h31)), .INITVAL_32(initval(gb, 'h32)),
            .INITVAL_33(initval(gb, 'h33)), .INITVAL_34(initval(gb, 'h34)), .INITVAL_35(initval(gb, 'h35)),
            .INITVAL_36(initval(gb, 'h36)), .INITVAL_37(initval(gb, 'h37)), .INITVAL_38(initval(gb, 'h38)),
            .INITVAL_39(initval(gb, 'h39)), .INITVAL_3A(initval(gb, 'h3a)), .INITVAL_3B(initval(gb, 'h3b)),
            .INITVAL_3C(initval(gb, 'h3c)), .INITVAL_3D(initval(gb, 'h3d)), .INITVAL_3E(initval(gb, 'h3e)),
            .INITVAL_3F(initval(gb, 'h3f))
        ) u_bram (
            .CLKA(clk), .CEA(en), .OCEA(en), .WEA(1'b0), .RSTA(1'b0), .CSA0(1'b0), .CSA1(1'b0), .CSA2(1'b0),
            .ADA13(pin_addr[13]), .ADA12(pin_addr[12]), .ADA11(pin_addr[11]), .ADA10(pin_addr[10]),
            .ADA9(pin_addr[9]), .ADA8(pin_addr[8]), .ADA7(pin_addr[7]), .ADA6(pin_addr[6]), .ADA5(pin_addr[5]),
            .ADA4(pin_addr[4]), .ADA3(pin_addr[3]), .ADA2(pin_addr[2]), .ADA1(pin_addr[1]), .ADA0(pin_addr[0]),
            .DIA17(1'b0), .DIA16(1'b0), .DIA15(1'b0), .DIA14(1'b0), .DIA13(1'b0), .DIA12(1'b0), .DIA11(1'b0),
            .DIA10(1'b0), .DIA9(1'b0), .DIA8(1'b0), .DIA7(1'b0), .DIA6(1'b0), .DIA5(1'b0), .DIA4(1'b0),
            .DIA3(1'b0), .DIA2(1'b0), .DIA1(1'b0), .DIA0(1'b0),
            .DOA17(doa[17]), .DOA16(doa[16]), .DOA15(doa[15]), .DOA14(doa[14]), .DOA13(doa[13]), .DOA12(doa[12]),
            .DOA11(doa[11]), .DOA10(doa[10]), .DOA9(doa[9]), .DOA8(doa[8]), .DOA7(doa[7]), .DOA6(doa[6]),
            .DOA5(doa[5]), .DOA4(doa[4]), .DOA3(doa[3]), .DOA2(doa[2]), .DOA1(doa[1]), .DOA0(doa[0]),
            .CLKB(1'b0), .CEB(1'b0), .OCEB(1'b0), .WEB(1'b0), .RSTB(1'b0), .CSB0(1'b0), .CSB1(1'b0), .CSB2(1'b0),
            .ADB13(1'b0), .ADB12(1'b0), .ADB11(1'b0), .ADB10(1'b0), .ADB9(1'b0), .ADB8(1'b0), .ADB7(1'b0),
            .ADB6(1'b0), .ADB5(1'b0), .ADB4(1'b0), .ADB3(1'b0), .ADB2(1'b0), .ADB1(1'b0), .ADB0(1'b0),
            .DIB17(1'b0), .DIB16(1'b0), .DIB15(1'b0), .DIB14(1'b0), .DIB13(1'b0), .DIB12(1'b0), .DIB11(1'b0),
            .DIB10(1'b0), .DIB9(1'b0), .DIB8(1'b0), .DIB7(1'b0), .DIB6(1'b0), .DIB5(1'b0), .DIB4(1'b0),
            .DIB3(1'b0), .DIB2(1'b0), .DIB1(1'b0), .DIB0(1'b0)
        );
        assign wide_q[gb*MODE_W+:MODE_W] = doa[MODE_W-1:0];
    end
    assign data_q = wide_q[WORD_BITS-1:0];
`else
    // ---- behavioural: the same registers ----------------------------------------------------------
    reg [WORD_BITS-1:0] mem[0:DEPTH-1];

    initial begin
        $readmemh(ROM_FILE, mem);
`ifdef __ICARUS__
        // Icarus only warns on a missing or short image; a ROM of X must not run silently.
        if (^mem[0] === 1'bx || ^mem[DEPTH-1] === 1'bx) $fatal(1, "ts_rom: %0s: missing or short image", ROM_FILE);
`endif
    end

    reg [WORD_BITS-1:0] array_q;  // the array's read (the block RAM's address register)
    always @(posedge clk) begin
        if (en) array_q <= mem[addr];
    end

    if (OUTREG != 0) begin : g_outreg
        reg [WORD_BITS-1:0] out_q;
        always @(posedge clk) begin
            if (en) out_q <= array_q;
        end
        assign data_q = out_q;
    end else begin : g_noreg
        assign data_q = array_q;
    end
`endif
endmodule

`default_nettype wire
