`timescale 1ns / 1ps
`default_nettype none
// ts_mulw: a product of LAT cycles: one block, or operands wider than a block's ports over registered blocks and split adders.

`include "ts_lat.vh"

// p = a * b exactly. LAT = `TS_MUL_LAT: one ts_mul block, as it is (a core picks
// it when every operand fits the block's ports: `TS_MUL_LAT_FOR in ts_lat.vh).
// LAT = `TS_MULW_LAT: the block, then two levels of ts_add, so that products of any
// width up to the split's reach arrive together, and no stage holds a carry chain
// between blocks. (Yosys, given a wide product, splits it too, but with an
// unregistered carry chain between the blocks: that path ran below 100 MHz.)
//
// Operands that fit a block's port: the block, then the adders' stages as registers.
// a up to 36 bits, b that fits the port or is unsigned with one bit more (19): the
// two-block split. a = a_hi 2^18 + a_lo, a_lo the 18 low bits (unsigned), a_hi the
// rest (with a's sign); b = b_top 2^18 + b_lo when b has 19 bits. Then
//   p = a_lo b_lo + (a_hi b_lo + b_top a) 2^18
// with a_lo b_lo and a_hi b_lo on two ts_mul blocks, the bracket on one ts_add and the
// final sum's upper part on another: the low 18 bits of p are those of a_lo b_lo.
// Otherwise, when a has at most 3 limbs of 18 bits, b at most 2, and there are at
// most 4 limb products: the limb split. Each operand is cut into 18-bit limbs, the
// lower ones unsigned, the top one with the operand's sign (widened to 2 bits when
// a single bit is left); the limb products a_i b_j 2^(18 (i + j)), one block each, are
// summed in pairs, then the pairs. Wider still (formats beyond every reported one):
// ts_mul's behavioural product padded to the same latency, which Yosys splits itself.
module ts_mulw #(
    // width of a, bits
    parameter integer A_W = 33,
    // 1: a is two's complement; 0: unsigned
    parameter integer A_SIGNED = 1,
    // width of b, bits
    parameter integer B_W = 16,
    // 1: b is two's complement; 0: unsigned
    parameter integer B_SIGNED = 1,
    // latency: `TS_MUL_LAT (one block) or `TS_MULW_LAT (the splits)
    parameter integer LAT = `TS_MULW_LAT
) (
    input  wire                 clk,
    input  wire                 en,   // every register loads
    input  wire [      A_W-1:0] a,
    input  wire [      B_W-1:0] b,
    output wire [A_W + B_W-1:0] p
);
    localparam integer P_W = A_W + B_W;
    localparam integer L = `TS_MUL_PORT_W;  // bits of a limb, and the port width
    localparam integer B_TOP = (B_SIGNED == 0 && B_W == L + 1) ? 1 : 0;  // b's 19th bit, added as a copy of a
    localparam integer BL_W = B_W - B_TOP;
    localparam integer SPLIT = (A_W > L) ? 1 : 0;
    localparam integer FITS = (A_W <= L && B_W <= L) ? 1 : 0;
    localparam integer COVERED = (A_W <= 2 * L && (B_W <= L || B_TOP != 0)) ? 1 : 0;
    // a_hi's width: the bits above the low limb, widened to 2 when one is left (a 1-bit
    // signed block port is illegal: ts_mul stops)
    localparam integer AH_W = (SPLIT == 0) ? 1 : (A_W - L < 2) ? 2 : A_W - L;
    localparam integer LAT_MUL = `TS_MUL_LAT;
    // the limb split: limbs of a and b, the top limbs' widths (at least 2: a 1-bit signed limb is widened)
    localparam integer NA = (A_W + L - 1) / L;
    localparam integer NB = (B_W + L - 1) / L;
    localparam integer TA_W = (A_W - L * (NA - 1) < 2) ? 2 : A_W - L * (NA - 1);
    localparam integer TB_W = (B_W - L * (NB - 1) < 2) ? 2 : B_W - L * (NB - 1);
    localparam integer LIMBS = (NA <= 3 && NB <= 2 && NA * NB <= 4) ? 1 : 0;

    generate
        if (A_W < 2 || B_W < 2 || (LAT != `TS_MUL_LAT && LAT != `TS_MULW_LAT)) begin : g_bad_params
            initial $fatal(1, "ts_mulw: A_W=%0d B_W=%0d LAT=%0d: expected widths >= 2, LAT `TS_MUL_LAT (%0d) or `TS_MULW_LAT (%0d)",
                           A_W, B_W, LAT, `TS_MUL_LAT, `TS_MULW_LAT);
        end
        if (`TS_MULW_LAT != `TS_MUL_LAT + 2 * `TS_ADD_LAT) begin : g_bad_latency
            initial $fatal(1, "ts_mulw: `TS_MULW_LAT=%0d: expected `TS_MUL_LAT + 2 `TS_ADD_LAT", `TS_MULW_LAT);
        end
    endgenerate

    function automatic [P_W-1:0] ext_a(input [A_W-1:0] v);
        ext_a = {{(P_W - A_W) {A_SIGNED != 0 && v[A_W-1]}}, v};
    endfunction

    generate
        if (LAT == `TS_MUL_LAT) begin : g_block
            ts_mul #(.A_W(A_W), .A_SIGNED(A_SIGNED), .B_W(B_W), .B_SIGNED(B_SIGNED)) u_mul (
                .clk(clk), .en(en), .a(a), .b(b), .p(p)
            );
        end else if (FITS != 0) begin : g_one
            // one block; the adders' stages become plain registers
            wire [P_W-1:0] p1;
            ts_mul #(.A_W(A_W), .A_SIGNED(A_SIGNED), .B_W(B_W), .B_SIGNED(B_SIGNED)) u_mul (
                .clk(clk), .en(en), .a(a), .b(b), .p(p1)
            );
            ts_delay #(.DATA_W(P_W), .DEPTH(2 * `TS_ADD_LAT)) u_pad (.clk(clk), .en(en), .din(p1), .dout(p));
        end else if (COVERED != 0) begin : g_split
            wire [BL_W-1:0] b_lo = b[BL_W-1:0];
            wire b_top = (B_TOP != 0) & b[B_W-1];
            // a_lo b_lo: the low limb is unsigned; b keeps its sign
            localparam integer LO_AW = (SPLIT != 0) ? L : A_W;
            localparam integer LO_ASIGNED = (SPLIT != 0) ? 0 : A_SIGNED;
            localparam integer PLO_W = LO_AW + BL_W;
            wire [LO_AW-1:0] a_lo = a[LO_AW-1:0];
            wire [PLO_W-1:0] p_lo;
            ts_mul #(.A_W(LO_AW), .A_SIGNED(LO_ASIGNED), .B_W(BL_W), .B_SIGNED(B_SIGNED)) u_lo (
                .clk(clk), .en(en), .a(a_lo), .b(b_lo), .p(p_lo)
            );
            // a_hi b_lo (zero when a fits the low limb)
            localparam integer PHI_W = (SPLIT != 0) ? AH_W + BL_W : 1;
            wire [PHI_W-1:0] p_hi;
            if (SPLIT != 0) begin : g_hi
                wire [AH_W-1:0] a_hi;
                if (A_W - L < 2) begin : g_widen
                    // the one bit above the low limb, repeated as the sign (signed a) or with a 0 above
                    assign a_hi = {A_SIGNED != 0 && a[A_W-1], a[A_W-1]};
                end else begin : g_as_is
                    assign a_hi = a[A_W-1:L];
                end
                ts_mul #(.A_W(AH_W), .A_SIGNED(A_SIGNED), .B_W(BL_W), .B_SIGNED(B_SIGNED)) u_hi (
                    .clk(clk), .en(en), .a(a_hi), .b(b_lo), .p(p_hi)
                );
            end else begin : g_no_hi
                assign p_hi = {PHI_W{1'b0}};
            end
            // the bracket, a_hi b_lo + b_top a, in units of 2^L
            wire [A_W-1:0] a_m;
            wire b_top_m;
            ts_delay #(.DATA_W(A_W + 1), .DEPTH(LAT_MUL)) u_a_m (.clk(clk), .en(en), .din({b_top, a}), .dout({b_top_m, a_m}));
            // Waiver: only the bracket's H_W bits of the extended a are added.
            /* verilator lint_off UNUSEDSIGNAL */
            wire [P_W-1:0] a_ext = ext_a(a_m);
            /* verilator lint_on UNUSEDSIGNAL */
            localparam integer H_W = P_W - L + 1;
            wire [H_W-1:0] top_m = b_top_m ? a_ext[H_W-1:0] : {H_W{1'b0}};
            // high part H = p_hi + b_top a (in units of 2^L), then p = H 2^L + p_lo
            wire [H_W-1:0] hi_ext = {{(H_W - PHI_W) {(A_SIGNED != 0 || B_SIGNED != 0) && p_hi[PHI_W-1]}}, p_hi};
            wire [H_W-1:0] h_sum;
            ts_add #(.W(H_W)) u_h (.clk(clk), .en(en), .a(hi_ext), .b(top_m), .s(h_sum));
            wire [PLO_W-1:0] p_lo_d;
            ts_delay #(.DATA_W(PLO_W), .DEPTH(`TS_ADD_LAT)) u_lo_d (.clk(clk), .en(en), .din(p_lo), .dout(p_lo_d));
            // upper bits: H + (p_lo >> L), p_lo signed when either of its operands is
            localparam integer LO_SIGNED = (LO_ASIGNED != 0 || B_SIGNED != 0) ? 1 : 0;
            wire [H_W-1:0] lo_up = {{(H_W - (PLO_W - L)) {LO_SIGNED != 0 && p_lo_d[PLO_W-1]}}, p_lo_d[PLO_W-1:L]};
            wire [H_W-1:0] up;
            ts_add #(.W(H_W)) u_up (.clk(clk), .en(en), .a(h_sum), .b(lo_up), .s(up));
            wire [L-1:0] low_bits;
            ts_delay #(.DATA_W(L), .DEPTH(`TS_ADD_LAT)) u_low (.clk(clk), .en(en), .din(p_lo_d[L-1:0]), .dout(low_bits));
            // Waiver: the top bit of the upper sum is its sign copy beyond P_W.
            /* verilator lint_off UNUSEDSIGNAL */
            wire [H_W-1:0] up_all = up;
            /* verilator lint_on UNUSEDSIGNAL */
            assign p = {up_all[P_W-L-1:0], low_bits};
        end else if (LIMBS != 0) begin : g_limbs
            // the operands widened to whole limbs (the top limb's sign repeated)
            wire [L*(NA-1)+TA_W-1:0] a_x = {{(L * (NA - 1) + TA_W - A_W) {A_SIGNED != 0 && a[A_W-1]}}, a};
            wire [L*(NB-1)+TB_W-1:0] b_x = {{(L * (NB - 1) + TB_W - B_W) {B_SIGNED != 0 && b[B_W-1]}}, b};
            // term t = i + NA j: a_i b_j 2^(L (i + j)) in P_W bits (modulo 2^P_W, exact in the sum)
            wire [4*P_W-1:0] terms;
            genvar i, j;
            for (j = 0; j < 2; j = j + 1) begin : g_b
                for (i = 0; i < 3; i = i + 1) begin : g_a
                    if (i < NA && j < NB) begin : g_term
                        localparam integer AI_W = (i == NA - 1) ? TA_W : L;
                        localparam integer AI_S = (i == NA - 1) ? A_SIGNED : 0;
                        localparam integer BJ_W = (j == NB - 1) ? TB_W : L;
                        localparam integer BJ_S = (j == NB - 1) ? B_SIGNED : 0;
                        localparam integer T_W = AI_W + BJ_W;
                        localparam integer SH = L * (i + j);
                        localparam integer TS = (AI_S != 0 || BJ_S != 0) ? 1 : 0;
                        wire [T_W-1:0] t;
                        ts_mul #(.A_W(AI_W), .A_SIGNED(AI_S), .B_W(BJ_W), .B_SIGNED(BJ_S)) u_limb (
                            .clk(clk), .en(en), .a(a_x[L*i+:AI_W]), .b(b_x[L*j+:BJ_W]), .p(t)
                        );
                        // Waiver: the sign-extended term's bits above P_W - SH drop out modulo 2^P_W.
                        /* verilator lint_off UNUSEDSIGNAL */
                        wire [P_W+T_W-1:0] t_ext = {{P_W{TS != 0 && t[T_W-1]}}, t};
                        /* verilator lint_on UNUSEDSIGNAL */
                        if (SH == 0) begin : g_unshifted
                            assign terms[(i+NA*j)*P_W+:P_W] = t_ext[P_W-1:0];
                        end else begin : g_shifted
                            assign terms[(i+NA*j)*P_W+:P_W] = {t_ext[P_W-SH-1:0], {SH{1'b0}}};
                        end
                    end
                end
            end
            localparam integer NT = NA * NB;  // terms present; the rest are zero
            if (NT < 4) begin : g_zero_terms
                assign terms[4*P_W-1:NT*P_W] = {((4 - NT) * P_W) {1'b0}};
            end
            // the pairs, then their sum
            wire [P_W-1:0] s01, s23;
            ts_add #(.W(P_W)) u_s01 (.clk(clk), .en(en), .a(terms[0*P_W+:P_W]), .b(terms[1*P_W+:P_W]), .s(s01));
            ts_add #(.W(P_W)) u_s23 (.clk(clk), .en(en), .a(terms[2*P_W+:P_W]), .b(terms[3*P_W+:P_W]), .s(s23));
            ts_add #(.W(P_W)) u_sum (.clk(clk), .en(en), .a(s01), .b(s23), .s(p));
        end else begin : g_wide
            // beyond the splits: one behavioural product (ts_mul falls back to it too), padded
            wire [P_W-1:0] p1;
            ts_mul #(.A_W(A_W), .A_SIGNED(A_SIGNED), .B_W(B_W), .B_SIGNED(B_SIGNED)) u_mul (
                .clk(clk), .en(en), .a(a), .b(b), .p(p1)
            );
            ts_delay #(.DATA_W(P_W), .DEPTH(2 * `TS_ADD_LAT)) u_pad (.clk(clk), .en(en), .din(p1), .dout(p));
        end
    endgenerate
endmodule

`default_nettype wire
