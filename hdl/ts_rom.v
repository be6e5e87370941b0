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
    localparam integer ROW_BITS = 320;  // one INITVAL
    localparam integer WORDS_PER_ROW = ROW_BITS / 20 * 18 / MODE_W;  // an INITVAL row: 16 slots of 20 bits, 18 used

    if (ADDR_BITS > 11) begin : g_too_deep
        initial $fatal(1, "ts_rom: ADDR_BITS=%0d: the ECP5 mapping covers up to 2048 words (one DP16KD per 9 bits)", ADDR_BITS);
    end
    if (INIT == 0) begin : g_no_init
        initial $fatal(1, "ts_rom: INIT is empty: ECP5 synthesis takes the image as a parameter (tanspace.synth sets it from %0s)",
                       ROM_FILE);
    end

    // INITVAL row r of block b: slot s (20 bits) holds 18 bits, words s*18/MODE_W.. in order.
    // One call per block fills all its rows: Yosys's cost is per call (a call per row took
    // twice as long to elaborate a 2048-word image).
    localparam integer ROWS = 64;  // INITVAL_00 .. INITVAL_3F
    localparam integer TOTAL = DEPTH * WORD_BITS;
    localparam [TOTAL+MODE_W-1:0] INIT_PAD = {{MODE_W{1'b0}}, INIT};  // a slice past the end reads zeros
    // Waiver: the integers here index bits of the rows; their upper bits are never set.
    /* verilator lint_off UNUSEDSIGNAL */
    function automatic [ROWS*ROW_BITS-1:0] initvals(input integer b);
        integer word, pos, have;
        begin
            initvals = 0;  // zero-extended: a row past the image stays zero
            have = (WORD_BITS - b * MODE_W < MODE_W) ? WORD_BITS - b * MODE_W : MODE_W;  // block b's bits of a word
            for (word = 0; word < DEPTH; word = word + 1) begin
                pos = (word / WORDS_PER_ROW) * ROW_BITS + ((word % WORDS_PER_ROW) * MODE_W / 18) * 20
                    + ((word % WORDS_PER_ROW) * MODE_W) % 18;
                initvals[pos+:MODE_W] = INIT_PAD[word*WORD_BITS+b*MODE_W+:MODE_W] & ~({MODE_W{1'b1}} << have);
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
        localparam [ROWS*ROW_BITS-1:0] IV = initvals(gb);  // block gb's INITVALs, row r at r*ROW_BITS
        DP16KD #(
            .DATA_WIDTH_A(MODE_W), .DATA_WIDTH_B(MODE_W),
            .REGMODE_A((OUTREG != 0) ? "OUTREG" : "NOREG"), .REGMODE_B("NOREG"),
            .RESETMODE("SYNC"), .ASYNC_RESET_RELEASE("SYNC"), .CSDECODE_A("0b000"), .CSDECODE_B("0b000"),
            .WRITEMODE_A("NORMAL"), .WRITEMODE_B("NORMAL"), .GSR("DISABLED"),
            .INITVAL_00(IV['h00*ROW_BITS+:ROW_BITS]), .INITVAL_01(IV['h01*ROW_BITS+:ROW_BITS]), .INITVAL_02(IV['h02*ROW_BITS+:ROW_BITS]),
            .INITVAL_03(IV['h03*ROW_BITS+:ROW_BITS]), .INITVAL_04(IV['h04*ROW_BITS+:ROW_BITS]), .INITVAL_05(IV['h05*ROW_BITS+:ROW_BITS]),
            .INITVAL_06(IV['h06*ROW_BITS+:ROW_BITS]), .INITVAL_07(IV['h07*ROW_BITS+:ROW_BITS]), .INITVAL_08(IV['h08*ROW_BITS+:ROW_BITS]),
            .INITVAL_09(IV['h09*ROW_BITS+:ROW_BITS]), .INITVAL_0A(IV['h0a*ROW_BITS+:ROW_BITS]), .INITVAL_0B(IV['h0b*ROW_BITS+:ROW_BITS]),
            .INITVAL_0C(IV['h0c*ROW_BITS+:ROW_BITS]), .INITVAL_0D(IV['h0d*ROW_BITS+:ROW_BITS]), .INITVAL_0E(IV['h0e*ROW_BITS+:ROW_BITS]),
            .INITVAL_0F(IV['h0f*ROW_BITS+:ROW_BITS]), .INITVAL_10(IV['h10*ROW_BITS+:ROW_BITS]), .INITVAL_11(IV['h11*ROW_BITS+:ROW_BITS]),
            .INITVAL_12(IV['h12*ROW_BITS+:ROW_BITS]), .INITVAL_13(IV['h13*ROW_BITS+:ROW_BITS]), .INITVAL_14(IV['h14*ROW_BITS+:ROW_BITS]),
            .INITVAL_15(IV['h15*ROW_BITS+:ROW_BITS]), .INITVAL_16(IV['h16*ROW_BITS+:ROW_BITS]), .INITVAL_17(IV['h17*ROW_BITS+:ROW_BITS]),
            .INITVAL_18(IV['h18*ROW_BITS+:ROW_BITS]), .INITVAL_19(IV['h19*ROW_BITS+:ROW_BITS]), .INITVAL_1A(IV['h1a*ROW_BITS+:ROW_BITS]),
            .INITVAL_1B(IV['h1b*ROW_BITS+:ROW_BITS]), .INITVAL_1C(IV['h1c*ROW_BITS+:ROW_BITS]), .INITVAL_1D(IV['h1d*ROW_BITS+:ROW_BITS]),
            .INITVAL_1E(IV['h1e*ROW_BITS+:ROW_BITS]), .INITVAL_1F(IV['h1f*ROW_BITS+:ROW_BITS]), .INITVAL_20(IV['h20*ROW_BITS+:ROW_BITS]),
            .INITVAL_21(IV['h21*ROW_BITS+:ROW_BITS]), .INITVAL_22(IV['h22*ROW_BITS+:ROW_BITS]), .INITVAL_23(IV['h23*ROW_BITS+:ROW_BITS]),
            .INITVAL_24(IV['h24*ROW_BITS+:ROW_BITS]), .INITVAL_25(IV['h25*ROW_BITS+:ROW_BITS]), .INITVAL_26(IV['h26*ROW_BITS+:ROW_BITS]),
            .INITVAL_27(IV['h27*ROW_BITS+:ROW_BITS]), .INITVAL_28(IV['h28*ROW_BITS+:ROW_BITS]), .INITVAL_29(IV['h29*ROW_BITS+:ROW_BITS]),
            .INITVAL_2A(IV['h2a*ROW_BITS+:ROW_BITS]), .INITVAL_2B(IV['h2b*ROW_BITS+:ROW_BITS]), .INITVAL_2C(IV['h2c*ROW_BITS+:ROW_BITS]),
            .INITVAL_2D(IV['h2d*ROW_BITS+:ROW_BITS]), .INITVAL_2E(IV['h2e*ROW_BITS+:ROW_BITS]), .INITVAL_2F(IV['h2f*ROW_BITS+:ROW_BITS]),
            .INITVAL_30(IV['h30*ROW_BITS+:ROW_BITS]), .INITVAL_31(IV['h31*ROW_BITS+:ROW_BITS]), .INITVAL_32(IV['h32*ROW_BITS+:ROW_BITS]),
            .INITVAL_33(IV['h33*ROW_BITS+:ROW_BITS]), .INITVAL_34(IV['h34*ROW_BITS+:ROW_BITS]), .INITVAL_35(IV['h35*ROW_BITS+:ROW_BITS]),
            .INITVAL_36(IV['h36*ROW_BITS+:ROW_BITS]), .INITVAL_37(IV['h37*ROW_BITS+:ROW_BITS]), .INITVAL_38(IV['h38*ROW_BITS+:ROW_BITS]),
            .INITVAL_39(IV['h39*ROW_BITS+:ROW_BITS]), .INITVAL_3A(IV['h3a*ROW_BITS+:ROW_BITS]), .INITVAL_3B(IV['h3b*ROW_BITS+:ROW_BITS]),
            .INITVAL_3C(IV['h3c*ROW_BITS+:ROW_BITS]), .INITVAL_3D(IV['h3d*ROW_BITS+:ROW_BITS]), .INITVAL_3E(IV['h3e*ROW_BITS+:ROW_BITS]),
            .INITVAL_3F(IV['h3f*ROW_BITS+:ROW_BITS])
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
