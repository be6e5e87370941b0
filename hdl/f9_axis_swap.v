`timescale 1ns / 1ps
`default_nettype none
// f9_axis_swap: the polar-axis select's wiring: swap the y and z components of A and N when axis_z is set.

// With axis_z the datapath sees (x, z, y): a reflection of the signed swizzle
// (x, -z, y) of method.md. f9_robust undoes the reflection's only effect, the
// sign of Y', by subtracting the other way round; so the select needs no
// negation, only these multiplexers (see model/robust.py).
module f9_axis_swap #(
    // W: bits per component
    parameter integer W = 16
) (
    input  wire         axis_z,
    input  wire [6*W-1:0] din,   // {Nz, Ny, Nx, Az, Ay, Ax}
    output wire [6*W-1:0] dout   // the same order; y and z exchanged when axis_z
);
    generate
        if (W < 2) begin : g_bad_params
            initial $fatal(1, "f9_axis_swap: W=%0d: expected >= 2", W);
        end
    endgenerate

    assign dout[0*W+:W] = din[0*W+:W];
    assign dout[1*W+:W] = axis_z ? din[2*W+:W] : din[1*W+:W];
    assign dout[2*W+:W] = axis_z ? din[1*W+:W] : din[2*W+:W];
    assign dout[3*W+:W] = din[3*W+:W];
    assign dout[4*W+:W] = axis_z ? din[5*W+:W] : din[4*W+:W];
    assign dout[5*W+:W] = axis_z ? din[4*W+:W] : din[5*W+:W];
endmodule

`default_nettype wire
