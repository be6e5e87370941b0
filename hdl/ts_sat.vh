// ts_sat.vh: the one saturation rule of model/spec.py, for the blocks that narrow (ts_rnd_sat, ts_narrow, ts_narrow_var).
//
// Included inside a module that has an OUT_W parameter (so no include guard: each
// module gets its own copy of the function, at its own width).

// The rounded value's low OUT_W bits when it fits the signed OUT_W-bit range, else
// the nearest end of that range: the most negative code for a negative value, the
// most positive for a positive one.
function automatic [OUT_W-1:0] ts_saturate(input fits, input negative, input [OUT_W-1:0] low);
    if (fits) ts_saturate = low;
    else if (negative) ts_saturate = {1'b1, {(OUT_W - 1) {1'b0}}};
    else ts_saturate = {1'b0, {(OUT_W - 1) {1'b1}}};
endfunction
