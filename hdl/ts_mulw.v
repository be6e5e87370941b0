`timescale 1ns / 1ps
`default_nettype none
// ts_mulw: a product wider than one 18x18 block, over two registered blocks and two split adders, `TS_MULW_LAT cycles.

`include "ts_lat.vh"

// p = a * b exactly. The split below takes a up to 36 bits and b that fits a block's
// port (18 bits) or is unsigned with one bit more (19: its top bit is added as a
// shifted copy of a); wider operands (formats beyond the defaults) get ts_mul's
// behavioural product padded to the same latency, which Yosys splits itself.
// Split: a = a_hi 2^18 + a_lo, a_lo the 18 low bits (unsigned), a_hi the rest (with
// a's sign); b = b_top 2^18 + b_lo when b has 19 bits. Then
//   p = a_lo b_lo + (a_hi b_lo + b_top a) 2^18
// with a_lo b_lo and a_hi b_lo on two ts_mul blocks (both registered), the bracket
// on one ts_add and the final sum's upper part on another: the low 18 bits of p are
// those of a_lo b_lo. When a fits one block's port as it is, one block does the
// product and registers pad it to the same latency, so callers always wait
// `TS_MULW_LAT cycles. (Yosys, given the wide product, splits it too, but with an
// unregistered carry chain between the blocks: that path ran below 100 MHz.)
module ts_mulw #(
    // width of a, bits (<= 36)
    parameter integer A_W = 33,
    // 1: a is two's complement; 0: unsigned
    parameter integer A_SIGNED = 1,
    // width of b, bits (<= 18, or 19 when unsigned)
    parameter integer B_W = 16,
    // 1: b is two's complement; 0: unsigned
    parameter integer B_SIGNED = 1
) (
    input  wire                 clk,
    input  wire                 en,   // every register loads
    input  wire [      A_W-1:0] a,
    input  wire [      B_W-1:0] b,
    output wire [A_W + B_W-1:0] p
);
    localparam integer P_W = A_W + B_W;
    localparam integer L = 18;  // bits of a_lo, and the port width
    localparam integer B_TOP = (B_SIGNED == 0 && B_W == L + 1) ? 1 : 0;  // b's 19th bit, added as a copy of a
    localparam integer BL_W = B_W - B_TOP;
    localparam integer SPLIT = (A_W > L) ? 1 : 0;
    localparam integer COVERED = (A_W <= 2 * L && (B_W <= L || B_TOP != 0)) ? 1 : 0;
    localparam integer AH_W = (SPLIT != 0) ? A_W - L : 1;
    localparam integer M = `TS_MUL_LAT;

    generate
        if (A_W < 2 || B_W < 2) begin : g_bad_params
            initial $fatal(1, "ts_mulw: A_W=%0d B_W=%0d: expected widths >= 2", A_W, B_W);
        end
        if (`TS_MULW_LAT != `TS_MUL_LAT + 2 * `TS_ADD_LAT) begin : g_bad_latency
            initial $fatal(1, "ts_mulw: `TS_MULW_LAT=%0d: expected `TS_MUL_LAT + 2 `TS_ADD_LAT", `TS_MULW_LAT);
        end
    endgenerate

    function automatic [P_W-1:0] ext_a(input [A_W-1:0] v);
        ext_a = {{(P_W - A_W) {A_SIGNED != 0 && v[A_W-1]}}, v};
    endfunction

    generate
        if (COVERED == 0) begin : g_wide
            // beyond the split: one behavioural product (ts_mul falls back to it too), padded
            wire [P_W-1:0] p1;
            ts_mul #(.A_W(A_W), .A_SIGNED(A_SIGNED), .B_W(B_W), .B_SIGNED(B_SIGNED)) u_mul (
                .clk(clk), .en(en), .a(a), .b(b), .p(p1)
            );
            ts_delay #(.DATA_W(P_W), .DEPTH(2 * `TS_ADD_LAT)) u_pad (.clk(clk), .en(en), .din(p1), .dout(p));
        end else if (SPLIT == 0 && B_TOP == 0) begin : g_one
            // one block; the adders' stages become plain registers
            wire [P_W-1:0] p1;
            ts_mul #(.A_W(A_W), .A_SIGNED(A_SIGNED), .B_W(B_W), .B_SIGNED(B_SIGNED)) u_mul (
                .clk(clk), .en(en), .a(a), .b(b), .p(p1)
            );
            ts_delay #(.DATA_W(P_W), .DEPTH(2 * `TS_ADD_LAT)) u_pad (.clk(clk), .en(en), .din(p1), .dout(p));
        end else begin : g_split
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
                wire [AH_W-1:0] a_hi = a[A_W-1:L];
                ts_mul #(.A_W(AH_W), .A_SIGNED(A_SIGNED), .B_W(BL_W), .B_SIGNED(B_SIGNED)) u_hi (
                    .clk(clk), .en(en), .a(a_hi), .b(b_lo), .p(p_hi)
                );
            end else begin : g_no_hi
                assign p_hi = {PHI_W{1'b0}};
            end
            // the bracket, a_hi b_lo + b_top a, in units of 2^L
            wire [A_W-1:0] a_m;
            wire b_top_m;
            ts_delay #(.DATA_W(A_W + 1), .DEPTH(M)) u_a_m (.clk(clk), .en(en), .din({b_top, a}), .dout({b_top_m, a_m}));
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
        end
    endgenerate
endmodule

`default_nettype wire
