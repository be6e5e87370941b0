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
// ts_add: carry chains of at most `TS_ADD_CHUNK bits, one per stage, so a W-bit sum
// takes `TS_ADD_LAT(W) cycles
`define TS_ADD_CHUNK 18
`define TS_ADD_LAT(w) (((w) + `TS_ADD_CHUNK - 1) / `TS_ADD_CHUNK)
`endif
