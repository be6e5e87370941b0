`timescale 1ns / 1ps
`default_nettype none
// f9_ar_addr: A_R ROM address of Ny, floor(|Ny| * 2**R), clamped to the last entry for |Ny| >= 1.

module f9_ar_addr #(
    // input width W, sQ1.(W-2)
    parameter integer W = 16,
    // ROM address bits R
    parameter integer ROM_ADDR_BITS = 10
) (
    input  wire signed [            W-1:0] ny,
    output reg         [ROM_ADDR_BITS-1:0] addr
);
    localparam integer FI = W - 2;  // fraction bits of Ny
    localparam integer R = ROM_ADDR_BITS;

    // |Ny| fits W bits unsigned, the most negative code included (2**(W-1)).
    // Waiver: the bits below the ROM index are dropped by design (floor).
    /* verilator lint_off UNUSEDSIGNAL */
    reg [W-1:0] mag;
    /* verilator lint_on UNUSEDSIGNAL */

    generate
        if (FI >= R) begin : g_shift_right
            always @(*) begin
                mag = ny[W-1] ? (~ny + 1'b1) : ny;
                // |Ny| >= 1 (the pole, or a non-unit normal) reads the last entry
                addr = (|mag[W-1:FI]) ? {R{1'b1}} : mag[FI-1:FI-R];
            end
        end else begin : g_shift_left
            // narrow inputs reach every 2**(R-FI)-th entry only
            always @(*) begin
                mag = ny[W-1] ? (~ny + 1'b1) : ny;
                addr = (|mag[W-1:FI]) ? {R{1'b1}} : {mag[FI-1:0], {(R - FI) {1'b0}}};
            end
        end
    endgenerate
endmodule

`default_nettype wire
