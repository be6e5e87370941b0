// ts_lat.vh: the latency, in clock cycles, of each registered building block of hdl/.
//
// One source of truth: the blocks implement these latencies (each checks its own
// structure against its define) and every core balances its delay lines with them.
`ifndef TS_LAT_VH
`define TS_LAT_VH
// ts_mul with REGISTERED=1: the DSP's input register, then its output register
`define TS_MUL_LAT 2
// ts_rom with OUTREG=1: the block RAM's address register, then its output register
`define TS_ROM_LAT 2
// ts_narrow: the rounding add, then the saturation
`define TS_NARROW_LAT 2
// ts_add (STAGES left at its default): the sum's carry chain split in two, one half per stage
`define TS_ADD_LAT 2
// ts_narrow_var: its own input registers, two shift stages, the rounding add (a ts_add),
// the saturation in two (the range check in groups, then the choice)
`define TS_NARROW_VAR_LAT (5 + `TS_ADD_LAT)
// ts_mulw: ts_mul on the parts of the wider operands, then two levels of ts_adds
`define TS_MULW_LAT (`TS_MUL_LAT + 2 * `TS_ADD_LAT)
// the operand width one multiplier block takes (the MULT18X18D's ports)
`define TS_MUL_PORT_W 18
// A core's product latency M, given the widest operand of the products it schedules by
// M: one block's when that operand fits a block's port, else the split product's. Every
// such product then takes M (ts_mulw with LAT = M), so one schedule serves every format.
`define TS_MUL_LAT_FOR(WIDEST_) (((WIDEST_) > `TS_MUL_PORT_W) ? `TS_MULW_LAT : `TS_MUL_LAT)
// ts_norm: group flags, the leading group, the coarse shift, the fine shift
`define TS_NORM_LAT 4
// ts_rsqrt: normalisation, the table address, the table; with the Newton step
// y0^2, M y0^2, 3 - t and y0 (3 - t), each product and rounding registered; M_ the
// latency of its products y0^2 and s d (its MUL_LAT)
`define TS_RSQRT_LAT_TABLE (`TS_NORM_LAT + 1 + `TS_ROM_LAT)
`define TS_RSQRT_LAT_NEWTON(M_) (`TS_RSQRT_LAT_TABLE + (M_) + 3 * `TS_NARROW_LAT + 2 * `TS_MULW_LAT + `TS_ADD_LAT + 1)
// ts_rsqrt, linear interpolation: the table, then slope * d, its rounding and the subtraction
`define TS_RSQRT_LAT_LINEAR(M_) (`TS_RSQRT_LAT_TABLE + (M_) + `TS_NARROW_LAT + `TS_ADD_LAT)
`endif
