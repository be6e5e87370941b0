`timescale 1ns / 1ps
`default_nettype none
// f9_ar_addr: A_R ROM address of Ny, floor(|Ny| * 2**R), clamped to the last entry for |Ny| >= 1.

module f9_ar_addr #(
    // input width W, sQ1.(W-2)
    parameter integer W = 16,
    // ROM address bits R
    parameter integer ROM_ADDR_BITS = 10,
    // 1: the inversion, |Ny| and the clamp each end in a register (latency 3); 0: combinational
    parameter integer PIPELINED = 0
) (
    input  wire                         clk,
    input  wire                         en,    // the registers load (PIPELINED = 1)
    input  wire signed [         W-1:0] ny,
    output wire        [ROM_ADDR_BITS-1:0] addr
);
    localparam integer FI = W - 2;  // fraction bits of Ny
    localparam integer R = ROM_ADDR_BITS;

    generate
        if (PIPELINED != 0 && PIPELINED != 1) begin : g_bad_params
            initial $fatal(1, "f9_ar_addr: PIPELINED=%0d: expected 0 or 1", PIPELINED);
        end
    endgenerate

    // |Ny| = (Ny ^ s) + s with s the sign; it fits W bits unsigned, the most negative
    // code included (2**(W-1)). Pipelined, the inversion, the carry chain of the +s
    // and the clamp each end in a register (a ts_delay of depth PIPELINED).
    wire sign_d = ny[W-1];
    wire [W-1:0] inv_d = ny ^ {W{sign_d}};
    wire sign;
    wire [W-1:0] inv, mag;
    ts_delay #(.DATA_W(W + 1), .DEPTH(PIPELINED)) u_inv (.clk(clk), .en(en), .din({sign_d, inv_d}), .dout({sign, inv}));
    ts_delay #(.DATA_W(W), .DEPTH(PIPELINED)) u_mag (.clk(clk), .en(en), .din(inv + {{(W - 1) {1'b0}}, sign}), .dout(mag));

    // Waiver: the bits below the ROM index are dropped by design (floor).
    /* verilator lint_off UNUSEDSIGNAL */
    wire [W-1:0] mag_all = mag;
    /* verilator lint_on UNUSEDSIGNAL */
    reg [R-1:0] addr_d;
    generate
        if (FI >= R) begin : g_shift_right
            // |Ny| >= 1 (the pole, or a non-unit normal) reads the last entry
            always @(*) addr_d = (|mag_all[W-1:FI]) ? {R{1'b1}} : mag_all[FI-1:FI-R];
        end else begin : g_shift_left
            // narrow inputs reach every 2**(R-FI)-th entry only
            always @(*) addr_d = (|mag_all[W-1:FI]) ? {R{1'b1}} : {mag_all[FI-1:0], {(R - FI) {1'b0}}};
        end
    endgenerate
    ts_delay #(.DATA_W(R), .DEPTH(PIPELINED)) u_addr (.clk(clk), .en(en), .din(addr_d), .dout(addr));
endmodule

`default_nettype wire
