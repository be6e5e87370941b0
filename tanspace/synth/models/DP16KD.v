`timescale 1ns / 1ps
`default_nettype none
// DP16KD: a behavioural model of the Lattice ECP5 16 kbit block RAM as a ROM, for gate-level simulation.

// Yosys ships only a black box for DP16KD (share/lattice/cells_sim_ecp5.v); this
// model covers what tanspace's netlists use, and stops elaboration on any other mode:
//   - port A read only (WEA low), DATA_WIDTH_A 18 (1024 words) or 9 (2048 words);
//   - REGMODE_A "NOREG" (data one cycle after the address, the array's read latch
//     enabled by CEA) or "OUTREG" (a second register behind it, enabled by OCEA);
//   - chip selects decoded as 0b000 and tied low;
//   - port B idle (Yosys's own ROM mapping holds CLKB, CEB and WEB low, DOB open):
//     CEB or WEB high stops the simulation, and DOB reads X.
// The contents come from INITVAL_00..3F: row r holds 16 slots of 20 bits, each slot
// one 18-bit word of the 1024 x 18 array in its low bits; a 9-bit port reads word
// a from slot a/2, bits [9 (a mod 2) +: 9] (Yosys's brams_map_16kd.v packs its INIT
// this way, and tests/test_ecp5.py checks ts_rom's packing against Yosys's own).
module DP16KD (
    input  wire DIA17, DIA16, DIA15, DIA14, DIA13, DIA12, DIA11, DIA10, DIA9, DIA8, DIA7, DIA6, DIA5, DIA4,
    input  wire DIA3, DIA2, DIA1, DIA0,
    input  wire ADA13, ADA12, ADA11, ADA10, ADA9, ADA8, ADA7, ADA6, ADA5, ADA4, ADA3, ADA2, ADA1, ADA0,
    input  wire CEA, OCEA, CLKA, WEA, RSTA,
    input  wire CSA2, CSA1, CSA0,
    output wire DOA17, DOA16, DOA15, DOA14, DOA13, DOA12, DOA11, DOA10, DOA9, DOA8, DOA7, DOA6, DOA5, DOA4,
    output wire DOA3, DOA2, DOA1, DOA0,
    input  wire DIB17, DIB16, DIB15, DIB14, DIB13, DIB12, DIB11, DIB10, DIB9, DIB8, DIB7, DIB6, DIB5, DIB4,
    input  wire DIB3, DIB2, DIB1, DIB0,
    input  wire ADB13, ADB12, ADB11, ADB10, ADB9, ADB8, ADB7, ADB6, ADB5, ADB4, ADB3, ADB2, ADB1, ADB0,
    input  wire CEB, OCEB, CLKB, WEB, RSTB,
    input  wire CSB2, CSB1, CSB0,
    output wire DOB17, DOB16, DOB15, DOB14, DOB13, DOB12, DOB11, DOB10, DOB9, DOB8, DOB7, DOB6, DOB5, DOB4,
    output wire DOB3, DOB2, DOB1, DOB0
);
    parameter DATA_WIDTH_A = 18;
    parameter DATA_WIDTH_B = 18;
    parameter REGMODE_A = "NOREG";
    parameter REGMODE_B = "NOREG";
    parameter RESETMODE = "SYNC";
    parameter ASYNC_RESET_RELEASE = "SYNC";
    parameter CSDECODE_A = "0b000";
    parameter CSDECODE_B = "0b000";
    parameter WRITEMODE_A = "NORMAL";
    parameter WRITEMODE_B = "NORMAL";
    parameter GSR = "ENABLED";
    parameter [319:0] INITVAL_00 = 320'd0;
    parameter [319:0] INITVAL_01 = 320'd0;
    parameter [319:0] INITVAL_02 = 320'd0;
    parameter [319:0] INITVAL_03 = 320'd0;
    parameter [319:0] INITVAL_04 = 320'd0;
    parameter [319:0] INITVAL_05 = 320'd0;
    parameter [319:0] INITVAL_06 = 320'd0;
    parameter [319:0] INITVAL_07 = 320'd0;
    parameter [319:0] INITVAL_08 = 320'd0;
    parameter [319:0] INITVAL_09 = 320'd0;
    parameter [319:0] INITVAL_0A = 320'd0;
    parameter [319:0] INITVAL_0B = 320'd0;
    parameter [319:0] INITVAL_0C = 320'd0;
    parameter [319:0] INITVAL_0D = 320'd0;
    parameter [319:0] INITVAL_0E = 320'd0;
    parameter [319:0] INITVAL_0F = 320'd0;
    parameter [319:0] INITVAL_10 = 320'd0;
    parameter [319:0] INITVAL_11 = 320'd0;
    parameter [319:0] INITVAL_12 = 320'd0;
    parameter [319:0] INITVAL_13 = 320'd0;
    parameter [319:0] INITVAL_14 = 320'd0;
    parameter [319:0] INITVAL_15 = 320'd0;
    parameter [319:0] INITVAL_16 = 320'd0;
    parameter [319:0] INITVAL_17 = 320'd0;
    parameter [319:0] INITVAL_18 = 320'd0;
    parameter [319:0] INITVAL_19 = 320'd0;
    parameter [319:0] INITVAL_1A = 320'd0;
    parameter [319:0] INITVAL_1B = 320'd0;
    parameter [319:0] INITVAL_1C = 320'd0;
    parameter [319:0] INITVAL_1D = 320'd0;
    parameter [319:0] INITVAL_1E = 320'd0;
    parameter [319:0] INITVAL_1F = 320'd0;
    parameter [319:0] INITVAL_20 = 320'd0;
    parameter [319:0] INITVAL_21 = 320'd0;
    parameter [319:0] INITVAL_22 = 320'd0;
    parameter [319:0] INITVAL_23 = 320'd0;
    parameter [319:0] INITVAL_24 = 320'd0;
    parameter [319:0] INITVAL_25 = 320'd0;
    parameter [319:0] INITVAL_26 = 320'd0;
    parameter [319:0] INITVAL_27 = 320'd0;
    parameter [319:0] INITVAL_28 = 320'd0;
    parameter [319:0] INITVAL_29 = 320'd0;
    parameter [319:0] INITVAL_2A = 320'd0;
    parameter [319:0] INITVAL_2B = 320'd0;
    parameter [319:0] INITVAL_2C = 320'd0;
    parameter [319:0] INITVAL_2D = 320'd0;
    parameter [319:0] INITVAL_2E = 320'd0;
    parameter [319:0] INITVAL_2F = 320'd0;
    parameter [319:0] INITVAL_30 = 320'd0;
    parameter [319:0] INITVAL_31 = 320'd0;
    parameter [319:0] INITVAL_32 = 320'd0;
    parameter [319:0] INITVAL_33 = 320'd0;
    parameter [319:0] INITVAL_34 = 320'd0;
    parameter [319:0] INITVAL_35 = 320'd0;
    parameter [319:0] INITVAL_36 = 320'd0;
    parameter [319:0] INITVAL_37 = 320'd0;
    parameter [319:0] INITVAL_38 = 320'd0;
    parameter [319:0] INITVAL_39 = 320'd0;
    parameter [319:0] INITVAL_3A = 320'd0;
    parameter [319:0] INITVAL_3B = 320'd0;
    parameter [319:0] INITVAL_3C = 320'd0;
    parameter [319:0] INITVAL_3D = 320'd0;
    parameter [319:0] INITVAL_3E = 320'd0;
    parameter [319:0] INITVAL_3F = 320'd0;

    localparam OUTREG = REGMODE_A == "OUTREG";

    initial begin
        if ((DATA_WIDTH_A != 18 && DATA_WIDTH_A != 9) || (REGMODE_A != "NOREG" && REGMODE_A != "OUTREG")
            || CSDECODE_A != "0b000") begin
            $display("DP16KD %m: DATA_WIDTH_A=%0d REGMODE_A=%0s CSDECODE_A=%0s: this model covers 18 or 9, NOREG or OUTREG, 0b000",
                     DATA_WIDTH_A, REGMODE_A, CSDECODE_A);
            $finish(1);
        end
    end

    // ---- the 1024 x 18 array from the INITVAL rows ----------------------------------------------------
    reg [319:0] rows[0:63];
    reg [17:0] array[0:1023];
    integer w;
    initial begin
        rows[0] = INITVAL_00;
        rows[1] = INITVAL_01;
        rows[2] = INITVAL_02;
        rows[3] = INITVAL_03;
        rows[4] = INITVAL_04;
        rows[5] = INITVAL_05;
        rows[6] = INITVAL_06;
        rows[7] = INITVAL_07;
        rows[8] = INITVAL_08;
        rows[9] = INITVAL_09;
        rows[10] = INITVAL_0A;
        rows[11] = INITVAL_0B;
        rows[12] = INITVAL_0C;
        rows[13] = INITVAL_0D;
        rows[14] = INITVAL_0E;
        rows[15] = INITVAL_0F;
        rows[16] = INITVAL_10;
        rows[17] = INITVAL_11;
        rows[18] = INITVAL_12;
        rows[19] = INITVAL_13;
        rows[20] = INITVAL_14;
        rows[21] = INITVAL_15;
        rows[22] = INITVAL_16;
        rows[23] = INITVAL_17;
        rows[24] = INITVAL_18;
        rows[25] = INITVAL_19;
        rows[26] = INITVAL_1A;
        rows[27] = INITVAL_1B;
        rows[28] = INITVAL_1C;
        rows[29] = INITVAL_1D;
        rows[30] = INITVAL_1E;
        rows[31] = INITVAL_1F;
        rows[32] = INITVAL_20;
        rows[33] = INITVAL_21;
        rows[34] = INITVAL_22;
        rows[35] = INITVAL_23;
        rows[36] = INITVAL_24;
        rows[37] = INITVAL_25;
        rows[38] = INITVAL_26;
        rows[39] = INITVAL_27;
        rows[40] = INITVAL_28;
        rows[41] = INITVAL_29;
        rows[42] = INITVAL_2A;
        rows[43] = INITVAL_2B;
        rows[44] = INITVAL_2C;
        rows[45] = INITVAL_2D;
        rows[46] = INITVAL_2E;
        rows[47] = INITVAL_2F;
        rows[48] = INITVAL_30;
        rows[49] = INITVAL_31;
        rows[50] = INITVAL_32;
        rows[51] = INITVAL_33;
        rows[52] = INITVAL_34;
        rows[53] = INITVAL_35;
        rows[54] = INITVAL_36;
        rows[55] = INITVAL_37;
        rows[56] = INITVAL_38;
        rows[57] = INITVAL_39;
        rows[58] = INITVAL_3A;
        rows[59] = INITVAL_3B;
        rows[60] = INITVAL_3C;
        rows[61] = INITVAL_3D;
        rows[62] = INITVAL_3E;
        rows[63] = INITVAL_3F;
        for (w = 0; w < 1024; w = w + 1) array[w] = rows[w / 16][(w % 16) * 20 +: 18];
    end

    wire [13:0] ada = {ADA13, ADA12, ADA11, ADA10, ADA9, ADA8, ADA7, ADA6, ADA5, ADA4, ADA3, ADA2, ADA1, ADA0};

    // port A is read only here and port B idle (its inputs tied off, so checked at port
    // A's edges): any write, reset, chip select or port B enable is outside the model
    always @(posedge CLKA) begin
        if (WEA === 1'b1 || RSTA === 1'b1 || CSA0 === 1'b1 || CSA1 === 1'b1 || CSA2 === 1'b1
            || CEB === 1'b1 || WEB === 1'b1) begin
            $display("DP16KD %m: a write, reset or chip select on port A, or port B enabled: not covered by this model");
            $finish(1);
        end
    end

    reg [17:0] read_q, out_q;
    always @(posedge CLKA) begin
        if (CEA) begin
            if (DATA_WIDTH_A == 18) read_q <= array[ada[13:4]];
            else read_q <= {9'd0, array[ada[13:4]][ada[3]*9+:9]};
        end
        if (OCEA) out_q <= read_q;
    end
    wire [17:0] doa = OUTREG ? out_q : read_q;

    assign {DOA17, DOA16, DOA15, DOA14, DOA13, DOA12, DOA11, DOA10, DOA9, DOA8, DOA7, DOA6, DOA5, DOA4,
            DOA3, DOA2, DOA1, DOA0} = doa;
    assign {DOB17, DOB16, DOB15, DOB14, DOB13, DOB12, DOB11, DOB10, DOB9, DOB8, DOB7, DOB6, DOB5, DOB4,
            DOB3, DOB2, DOB1, DOB0} = {18{1'bx}};
endmodule

`default_nettype wire
