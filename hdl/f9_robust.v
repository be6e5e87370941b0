`timescale 1ns / 1ps
`default_nettype none
// f9_robust: formula (9) accurate up to the pole, with non-unit normals and a per-vector polar-axis select.

`include "tanspace_spec.vh"
`include "ts_lat.vh"
`include "ts_core.vh"

// Bit-exact with model/robust.py. Local vectors: the polar-axis select (the
// vector's axis bit) means the signed swizzle (x, -z, y) of A and N; it is wired
// as the reflection (x, z, y), Y' then subtracted the other way round (the two
// products trade operands, no negation: see model/robust.py). Then
//   P = Ax Nx + Az Nz,  A_N = P + Ay Ny,  d_x = Ax Nz - Az Nx,  c^2 = Nx^2 + Nz^2
//   Y' = Ay c^2 - Ny P                           (Ay - Ny A_N without the cancellation)
//   1/c = y_c 2^j (rsqrt table); d_x and Y' scaled by 2^j, then rounded (ts_narrow_var)
//   A'x = d_x / c,  A'y = Y' / c,  A'z = A_N        (NORMALIZE_N = 0: 11 multiplications)
//   A'y, A'z divided by |N| (a second rsqrt, of |N|^2)  (NORMALIZE_N = 1: 14 multiplications)
//   FINE = 1 (unit normals, TBN's accuracy: 15 multiplications): 1/c linearly interpolated
//   (ts_rsqrt LINEAR, one more); d_x, Y' normalised to sQ1.W; e = |N|^2 - 1 (Ny^2, one more),
//   A'y = Y' (1/c)(1 - e/2), A'z = A_N (1 - e/2) (two more): |N| divided out to first order
// At the exact pole (c^2 = 0) the frame of the limit from the +z side:
// A' = (Ax, -Ny Az, A_N), the same mux feeding d_x and P.
//
// Every step is a registered block of hdl/; Ay c^2 and Ny P, wider than one
// multiplier block, each take two (ts_mulw). Levels count clock edges after the
// operand register (level 0); LAT_MUL is `TS_MUL_LAT_FOR the widest operand of the
// other products (`TS_MUL_LAT at the defaults); MW, LAT_NRW, LAT_ADD are `TS_MULW_LAT,
// `TS_NARROW_LAT, `TS_ADD_LAT; RS the rsqrt's latency; LAT_NRV = `TS_NARROW_VAR_LAT:
//
//   value                                                   | ready at level
//   --------------------------------------------------------+-----------------------------------------------------
//   Ax Nx, Ay Ny, Az Nz, Ax Nz, Az Nx, Nx^2, Nz^2 (, Ny^2)  | LAT_MUL (the axis swap in front)
//   P, d_x, c^2; A_N, |N|^2                                 | L_S1 = LAT_MUL + LAT_ADD; L_S2 = LAT_MUL + 2 LAT_ADD
//   pole (c^2 = 0, in two stages); its fallback mux         | L_S1 + 2; L_MUX = L_S1 + 3
//   Ay c^2, Ny P (the axis swaps them); Y'                  | L_MUX + MW; + 3 (50 bits)
//   y_c 2^j_c = 1/c (fallback at the pole); k_c from j_c    | L_S1 + RS + 1; + 1 = L_K
//   d_x, Y' rounded by 2^j_c                                | L_K + LAT_NRV; max(L_YP, L_K) + LAT_NRV
//   y_n 2^j_n = 1/|N|; k_n              (NORMALIZE_N)       | L_S2 + RS; + 1
//   A'x = d_x y_c, A'y = Y' (y_c y_n or y_c), A'z = A_N y_n | each product, then rounded
//   FINE: e (|N|^2 - 1, rounded, saturated in two steps)    | L_E = L_S2 + LAT_ADD + 2 LAT_NRW
//   FINE: y_c (1 - e/2); A_N - A_N e/2                      | L_YCN; L_ZF (each LAT_MUL + LAT_NRW + LAT_ADD)
//   the result                                              | L_RES (the latest of the three)
module f9_robust #(
    // W: bits per input/output component, sQ1.(W-2)
    parameter integer W = `TS_W,
    // G: guard fraction bits (the normalised intermediates are sQ2.(W-2+G-1))
    parameter integer G = `TS_G,
    // 1: TBN's accuracy for unit normals (the linear rsqrt table, |N| to first order);
    // needs NORMALIZE_N = 0 and NEWTON = 0
    parameter integer FINE = 0,
    // the rsqrt table: address bits, image (ts_core.vh); with FINE its words hold slopes too
    `TS_RSQRT_PARAMS(`TS_ROBUST_RSQRT_ADDR_BITS, `TS_ROBUST_RSQRT_FILE, W + 2 + ((FINE != 0) ? W + 6 - RSQRT_ADDR_BITS : 0)),
    // 1: divide A'y, A'z by |N| (a second rsqrt): correct for non-unit normals
    parameter integer NORMALIZE_N = 1,
    // 1: refine each rsqrt with a Newton step (not needed for the 0.02 degree target)
    parameter integer NEWTON = 0,
    // 1: the per-vector polar-axis select (in_data[6W]); 0: always y (to measure its cost)
    parameter integer AXIS_SELECT = 1,
    // sideband bits carried with each vector, unchanged (ts_shell.v; ts_axis.v's tuser, tlast, tid, tdest); 0: none
    parameter integer SIDE_W = 0
) (
    // in_data {axis_z, Nz, Ny, Nx, Az, Ay, Ax}, axis_z 1 bit; out_data {A'z, A'y, A'x}; components sQ1.(W-2)
    `TS_CORE_PORTS(6 * W + 1)
);
    localparam integer FI = W - 2;
    localparam integer WM = W + G;  // normalised d_x, Y' (sQ2.FK) and the rounded A_N (sQ1.FM)
    localparam integer FM = FI + G;
    localparam integer FK = FM - 1;
    localparam integer PW = 2 * W;  // products, 2 FI fraction bits
    localparam integer WR = W + 2;  // rsqrt word, uQ1.FR
    localparam integer FR = W + 1;
    localparam integer SUM_W = PW + 2;  // A_N, |N|^2
    localparam integer YP_W = 3 * W + 2;  // Y', 3 FI fraction bits
    localparam integer PO_W = WM + WR;  // the final products, signed
    // j of 1/sqrt(x), x with 2 FI fraction bits: from J_MIN (x's top bit set) to FI
    localparam integer J_C_MIN = (2 * FI - PW + 1) >>> 1;  // c^2 in PW + 1 bits (rounded toward -inf: see below)
    localparam integer J_MAX = FI;
    // shifts: d_x 2 FI - FK - j_c, Y' 3 FI - FK - j_c, A'y FK + FR - FI - j_n, A'z FM + FR - FI - j_n;
    // k = J_MAX - j in 0..RANGE covers j from J_MAX - RANGE up, below every j that occurs
    localparam integer RANGE = FI + 2;
    localparam integer K_W = $clog2(RANGE + 1) < 3 ? 3 : $clog2(RANGE + 1);
    // the widest operand of the products scheduled by M (with FINE the rsqrt's slope and d too)
    localparam integer WIDEST_MD = (WM > WR) ? WM : WR;
    localparam integer SLOPE_W = W + 6 - RSQRT_ADDR_BITS;  // ts_rsqrt's SL_W; D is one less
    localparam integer WIDEST = (FINE != 0 && SLOPE_W > WIDEST_MD) ? SLOPE_W : WIDEST_MD;
    localparam integer LAT_MUL = `TS_MUL_LAT_FOR(WIDEST);
    localparam integer MW = `TS_MULW_LAT;
    localparam integer LAT_NRW = `TS_NARROW_LAT;
    localparam integer LAT_ADD = `TS_ADD_LAT;
    localparam integer LAT_NRV = `TS_NARROW_VAR_LAT;
    localparam integer RS = (FINE != 0) ? `TS_RSQRT_LAT_LINEAR(LAT_MUL) : (NEWTON != 0) ? `TS_RSQRT_LAT_NEWTON(LAT_MUL) : `TS_RSQRT_LAT_TABLE;
    // the normalised d_x, Y': sQ2.FK in WM bits, or with FINE sQ1.W in W + 2 bits
    localparam integer DN_W = (FINE != 0) ? W + 2 : WM;
    localparam integer DN_F = (FINE != 0) ? W : FK;
    // FINE: e = |N|^2 - 1 in EW bits with FE fraction bits (+-2**-6); A_N rounded to sQ1.FA for
    // its correction; the correction A_N e / 2 in CZ_W bits, 2 FI + 1 fraction bits (model/robust.py)
    localparam integer FE = (W + 7 < 2 * FI) ? W + 7 : 2 * FI;
    localparam integer EW = FE - 5;
    localparam integer FA = W;
    localparam integer AW = W + 2;
    localparam integer CZ_W = 2 * FI - 2;
    localparam integer A_YP = 3;  // stages of the 50-bit subtraction
    localparam integer L_S1 = LAT_MUL + LAT_ADD;
    localparam integer L_S2 = LAT_MUL + 2 * LAT_ADD;
    localparam integer L_POLE = L_S1 + 2;
    localparam integer L_MUX = L_POLE + 1;
    localparam integer L_YP = L_MUX + MW + A_YP;
    localparam integer L_RC = L_S1 + RS;  // y_c, j_c
    localparam integer L_K = L_RC + 2;  // k_c (after the pole's fallback)
    localparam integer L_DXN = L_K + LAT_NRV;
    localparam integer L_YP_IN = (L_YP > L_K) ? L_YP : L_K;
    localparam integer L_YPN = L_YP_IN + LAT_NRV;
    localparam integer L_RN = L_S2 + RS;  // y_n, j_n
    localparam integer L_X = L_DXN + LAT_MUL + LAT_NRW;
    localparam integer L_YY = ((L_RN > L_RC + 1) ? L_RN : L_RC + 1) + LAT_MUL + LAT_NRW;  // y_c y_n rounded
    localparam integer L_E = L_S2 + LAT_ADD + 2 * LAT_NRW;  // FINE: e
    localparam integer L_CE = (L_RC + 1 > L_E) ? L_RC + 1 : L_E;
    localparam integer L_YCN = L_CE + LAT_MUL + LAT_NRW + LAT_ADD;  // FINE: y_c (1 - e/2)
    localparam integer L_AE = (L_S2 + LAT_NRW > L_E) ? L_S2 + LAT_NRW : L_E;
    localparam integer L_ZF = L_AE + LAT_MUL + LAT_NRW + LAT_ADD;  // FINE: A_N (1 - e/2)
    localparam integer L_YIN = (FINE != 0) ? ((L_YPN > L_YCN) ? L_YPN : L_YCN)
                             : (NORMALIZE_N != 0) ? ((L_YPN > L_YY) ? L_YPN : L_YY) : L_YPN;
    localparam integer L_Y = L_YIN + LAT_MUL + ((NORMALIZE_N != 0) ? LAT_NRV : LAT_NRW);
    localparam integer L_AN = L_S2 + LAT_NRW;  // A_N rounded (to sQ1.FM, or to the output when NORMALIZE_N = 0)
    localparam integer L_ZIN = (L_AN > L_RN + 1) ? L_AN : L_RN + 1;
    localparam integer L_Z = (FINE != 0) ? L_ZF + LAT_NRW : (NORMALIZE_N != 0) ? L_ZIN + LAT_MUL + LAT_NRV : L_AN;
    localparam integer L_XY = (L_X > L_Y) ? L_X : L_Y;
    localparam integer L_RES = (L_XY > L_Z) ? L_XY : L_Z;

    // the formats it takes: tanspace/registry.py, through the generated include
    ts_formats #(.CORE("f9_robust"), .W(W), .G(G), `TS_LIMITS_F9_ROBUST) u_formats ();

    generate
        if (J_MAX - RANGE > J_C_MIN) begin : g_bad_range
            initial $fatal(1, "f9_robust: the shift range misses j = %0d", J_C_MIN);
        end
        if ((FINE != 0 && FINE != 1) || (FINE != 0 && (NORMALIZE_N != 0 || NEWTON != 0))) begin : g_bad_fine
            initial $fatal(1, "f9_robust: FINE=%0d NORMALIZE_N=%0d NEWTON=%0d: FINE is 0 or 1, and 1 takes neither",
                           FINE, NORMALIZE_N, NEWTON);
        end
    endgenerate

    wire en = 1'b1;  // the datapath never stalls (ts_shell.v: credit and output FIFO)
    // Waiver: one vector per cycle, so the phase is always 0.
    /* verilator lint_off UNUSEDSIGNAL */
    `TS_CORE_SHELL(6 * W + 1, L_RES + 1, 1);
    /* verilator lint_on UNUSEDSIGNAL */

    // ---- the axis select as wiring in front of the multipliers: (x, z, y), a reflection -----------------
    wire axis = (AXIS_SELECT != 0) & ops[6*W];
    wire [6*W-1:0] sw;
    f9_axis_swap #(.W(W)) u_axis (.axis_z(axis), .din(ops[6*W-1:0]), .dout(sw));
    wire signed [W-1:0] ax = sw[0*W+:W];
    wire signed [W-1:0] ay = sw[1*W+:W];
    wire signed [W-1:0] az = sw[2*W+:W];
    wire signed [W-1:0] nx = sw[3*W+:W];
    wire signed [W-1:0] ny = sw[4*W+:W];
    wire signed [W-1:0] nz = sw[5*W+:W];

    // ---- products (level M) and exact sums (L_S1, L_S2) --------------------------------------------------
    wire signed [PW-1:0] pxx, pyy, pzz, pxz, pzx, qx, qz;
    ts_mulw #(.A_W(W), .B_W(W), .LAT(LAT_MUL)) u_pxx (.clk(clk), .en(en), .a(ax), .b(nx), .p(pxx));
    ts_mulw #(.A_W(W), .B_W(W), .LAT(LAT_MUL)) u_pyy (.clk(clk), .en(en), .a(ay), .b(ny), .p(pyy));
    ts_mulw #(.A_W(W), .B_W(W), .LAT(LAT_MUL)) u_pzz (.clk(clk), .en(en), .a(az), .b(nz), .p(pzz));
    ts_mulw #(.A_W(W), .B_W(W), .LAT(LAT_MUL)) u_pxz (.clk(clk), .en(en), .a(ax), .b(nz), .p(pxz));
    ts_mulw #(.A_W(W), .B_W(W), .LAT(LAT_MUL)) u_pzx (.clk(clk), .en(en), .a(az), .b(nx), .p(pzx));
    ts_mulw #(.A_W(W), .B_W(W), .LAT(LAT_MUL)) u_qx (.clk(clk), .en(en), .a(nx), .b(nx), .p(qx));
    ts_mulw #(.A_W(W), .B_W(W), .LAT(LAT_MUL)) u_qz (.clk(clk), .en(en), .a(nz), .b(nz), .p(qz));

    wire signed [PW:0] p_s1, dx_s1;
    wire [PW:0] c2;
    wire signed [SUM_W-1:0] an;
    wire signed [PW-1:0] pyy_d;
    ts_add #(.W(PW + 1)) u_p (.clk(clk), .en(en), .a({pxx[PW-1], pxx}), .b({pzz[PW-1], pzz}), .s(p_s1));
    ts_add #(.W(PW + 1), .SUB(1)) u_dx (.clk(clk), .en(en), .a({pxz[PW-1], pxz}), .b({pzx[PW-1], pzx}), .s(dx_s1));
    ts_add #(.W(PW + 1)) u_c2 (.clk(clk), .en(en), .a({1'b0, qx}), .b({1'b0, qz}), .s(c2));
    ts_delay #(.DATA_W(PW), .DEPTH(LAT_ADD)) u_pyy_d (.clk(clk), .en(en), .din(pyy), .dout(pyy_d));
    ts_add #(.W(SUM_W)) u_an (.clk(clk), .en(en), .a({p_s1[PW], p_s1}), .b({{2{pyy_d[PW-1]}}, pyy_d}), .s(an));

    // ---- the pole: c^2 = 0, its zero test in two stages (level L_POLE) ---------------------------------
    // groups of 16 bits: two LUT levels each, then an AND of a few (groups of four left an
    // AND of nine, three levels, on a grade-6 path of precise)
    localparam integer ZB = 16;
    localparam integer ZG = (PW + 1 + ZB - 1) / ZB;
    wire [ZB*ZG-1:0] c2_pad = {{(ZB * ZG - PW - 1) {1'b0}}, c2};
    reg [ZG-1:0] c2_zero_q;
    reg pole_q;
    always @(posedge clk) begin : pole_test
        integer g;
        for (g = 0; g < ZG; g = g + 1) c2_zero_q[g] <= ~|c2_pad[ZB*g+:ZB];
        pole_q <= &c2_zero_q;
    end

    // ---- the pole's fallback feeds d_x and P: as if (Nx, Nz) = (0, 1) (level L_MUX) -----------------------
    wire signed [W-1:0] ax_m, az_m, ay_m, ny_m;
    wire axis_m;
    wire signed [PW:0] p_m, dx_m;
    wire [PW:0] c2_m;
    ts_delay #(.DATA_W(4 * W + 1), .DEPTH(L_POLE)) u_a_pole (
        .clk(clk), .en(en), .din({axis, ny, ay, az, ax}), .dout({axis_m, ny_m, ay_m, az_m, ax_m})
    );
    ts_delay #(.DATA_W(3 * PW + 3), .DEPTH(L_POLE - L_S1)) u_s1_pole (
        .clk(clk), .en(en), .din({c2, p_s1, dx_s1}), .dout({c2_m, p_m, dx_m})
    );
    wire signed [PW:0] py_m = pole_q ? {{3{az_m[W-1]}}, az_m, {FI{1'b0}}} : p_m;
    wire signed [PW+1:0] py_w = {py_m[PW], py_m};
    wire signed [PW+1:0] c2_w = {1'b0, c2_m};
    // Y' = Ay c^2 - Ny P; under the axis select Ny P - Ay c^2: the two products trade
    // operands here, a register ahead of the multipliers, so no multiplexer sits in
    // front of the subtraction's carry chain (both differences are exact: the same bits)
    reg signed [PW:0] dx_f_q;
    reg signed [PW+1:0] yp_a_q, yp_c_q;  // minuend's and subtrahend's wide factors
    reg signed [W-1:0] yp_b_q, yp_d_q;  // their component factors
    always @(posedge clk) begin
        dx_f_q <= pole_q ? {{3{ax_m[W-1]}}, ax_m, {FI{1'b0}}} : dx_m;  // Ax 2^FI: d_x as if (Nx, Nz) = (0, 1)
        yp_a_q <= axis_m ? py_w : c2_w;
        yp_b_q <= axis_m ? ny_m : ay_m;
        yp_c_q <= axis_m ? c2_w : py_w;
        yp_d_q <= axis_m ? ay_m : ny_m;
    end

    // ---- Y' = Ay c^2 - Ny P, exact (level L_YP) -------------------------------------------------------------
    wire signed [YP_W-1:0] yp_ab, yp_cd, yp;
    ts_mulw #(.A_W(PW + 2), .B_W(W)) u_yp_ab (.clk(clk), .en(en), .a(yp_a_q), .b(yp_b_q), .p(yp_ab));
    ts_mulw #(.A_W(PW + 2), .B_W(W)) u_yp_cd (.clk(clk), .en(en), .a(yp_c_q), .b(yp_d_q), .p(yp_cd));
    ts_add #(.W(YP_W), .SUB(1), .STAGES(A_YP)) u_yp (.clk(clk), .en(en), .a(yp_ab), .b(yp_cd), .s(yp));

    // ---- 1/c = y_c 2^j_c, the pole's fallback y_c = 1, j_c = 0; k_c = J_MAX - j_c (level L_K) ---------------
    wire [WR-1:0] y_c;
    wire signed [7:0] j_c;
    ts_rsqrt #(
        .W(W), .X_W(PW + 1), .X_FRAC(2 * FI), .ADDR_BITS(RSQRT_ADDR_BITS), .NEWTON(NEWTON), .LINEAR(FINE),
        .RSQRT_FILE(RSQRT_FILE), .INIT(RSQRT_INIT), .MUL_LAT(LAT_MUL)
    ) u_rsqrt_c (
        .clk(clk),
        .en (en),
        .x  (c2),
        .y  (y_c),
        .j  (j_c)
    );
    wire pole_rc;
    ts_delay #(.DATA_W(1), .DEPTH(L_RC - L_POLE)) u_pole_rc (.clk(clk), .en(en), .din(pole_q), .dout(pole_rc));
    reg [WR-1:0] yc_q;
    reg signed [7:0] jc_q;
    always @(posedge clk) begin
        yc_q <= pole_rc ? {1'b1, {FR{1'b0}}} : y_c;
        jc_q <= pole_rc ? 8'sd0 : j_c;
    end
    // Waiver: k fits K_W bits (0 <= J_MAX - j <= RANGE); the wider difference only holds it.
    /* verilator lint_off UNUSEDSIGNAL */
    wire signed [7:0] kc_full = J_MAX[7:0] - jc_q;
    /* verilator lint_on UNUSEDSIGNAL */
    reg [K_W-1:0] kc_q;
    always @(posedge clk) kc_q <= kc_full[K_W-1:0];

    // ---- d_x and Y' by 2^j_c, rounded to sQ2.FK (FINE: sQ1.W): shifts 2 FI - DN_F - j_c, 3 FI - DN_F - j_c ---
    wire signed [PW:0] dx_k;
    ts_delay #(.DATA_W(PW + 1), .DEPTH(L_K - L_MUX)) u_dx_k (.clk(clk), .en(en), .din(dx_f_q), .dout(dx_k));
    wire signed [DN_W-1:0] dxn, ypn;
    ts_narrow_var #(.IN_W(PW + 1), .SH_MIN(2 * FI - DN_F - J_MAX), .RANGE(RANGE), .OUT_W(DN_W), .K_W(K_W)) u_rnd_dx (
        .clk(clk), .en(en), .din(dx_k), .k(kc_q), .dout(dxn)
    );
    wire signed [YP_W-1:0] yp_k;
    wire [K_W-1:0] kc_yp;
    ts_delay #(.DATA_W(YP_W), .DEPTH(L_YP_IN - L_YP)) u_yp_k (.clk(clk), .en(en), .din(yp), .dout(yp_k));
    ts_delay #(.DATA_W(K_W), .DEPTH(L_YP_IN - L_K)) u_kc_yp (.clk(clk), .en(en), .din(kc_q), .dout(kc_yp));
    ts_narrow_var #(.IN_W(YP_W), .SH_MIN(3 * FI - DN_F - J_MAX), .RANGE(RANGE), .OUT_W(DN_W), .K_W(K_W)) u_rnd_yp (
        .clk(clk), .en(en), .din(yp_k), .k(kc_yp), .dout(ypn)
    );

    // ---- A'x = d_x y_c, rounded (level L_X) -----------------------------------------------------------------
    localparam integer SX = DN_F + FR - FI;
    localparam integer PD_W = DN_W + WR;  // d_x or Y' times a uQ1.FR factor, signed
    wire [WR-1:0] yc_x;
    ts_delay #(.DATA_W(WR), .DEPTH(L_DXN - L_RC - 1)) u_yc_x (.clk(clk), .en(en), .din(yc_q), .dout(yc_x));
    wire signed [PD_W-1:0] px;
    ts_mulw #(.A_W(DN_W), .B_W(WR), .B_SIGNED(0), .LAT(LAT_MUL)) u_px (.clk(clk), .en(en), .a(dxn), .b(yc_x), .p(px));
    wire signed [W-1:0] ox;
    ts_narrow #(.IN_W(PD_W), .SHIFT(SX), .OUT_W(W)) u_rnd_ox (.clk(clk), .en(en), .din(px), .dout(ox));

    wire signed [W-1:0] oy, oz;
    generate
        if (NORMALIZE_N != 0) begin : g_normalize
            // ---- 1/|N| = y_n 2^j_n, |N|^2 = c^2 + Ny^2 (level L_RN); k_n = J_MAX - j_n ----------------------
            wire signed [PW-1:0] qy, qy_d;
            ts_mulw #(.A_W(W), .B_W(W), .LAT(LAT_MUL)) u_qy (.clk(clk), .en(en), .a(ny), .b(ny), .p(qy));
            ts_delay #(.DATA_W(PW), .DEPTH(LAT_ADD)) u_qy_d (.clk(clk), .en(en), .din(qy), .dout(qy_d));
            wire [SUM_W-1:0] s2;
            ts_add #(.W(SUM_W)) u_s2 (.clk(clk), .en(en), .a({1'b0, c2}), .b({2'b0, qy_d}), .s(s2));
            wire [WR-1:0] y_n;
            wire signed [7:0] j_n;
            ts_rsqrt #(
                .W(W), .X_W(SUM_W), .X_FRAC(2 * FI), .ADDR_BITS(RSQRT_ADDR_BITS), .NEWTON(NEWTON),
                .RSQRT_FILE(RSQRT_FILE), .INIT(RSQRT_INIT), .MUL_LAT(LAT_MUL)
            ) u_rsqrt_n (
                .clk(clk),
                .en (en),
                .x  (s2),
                .y  (y_n),
                .j  (j_n)
            );
            /* verilator lint_off UNUSEDSIGNAL */
            wire signed [7:0] kn_full = J_MAX[7:0] - j_n;
            /* verilator lint_on UNUSEDSIGNAL */
            reg [K_W-1:0] kn_q;
            always @(posedge clk) kn_q <= kn_full[K_W-1:0];

            // ---- y_c y_n, rounded to uQ1.FR (level L_YY) --------------------------------------------------------
            localparam integer L_YYIN = (L_RN > L_RC + 1) ? L_RN : L_RC + 1;
            wire [WR-1:0] yc_yy, yn_yy;
            ts_delay #(.DATA_W(WR), .DEPTH(L_YYIN - L_RC - 1)) u_yc_yy (.clk(clk), .en(en), .din(yc_q), .dout(yc_yy));
            ts_delay #(.DATA_W(WR), .DEPTH(L_YYIN - L_RN)) u_yn_yy (.clk(clk), .en(en), .din(y_n), .dout(yn_yy));
            wire [2*WR-1:0] yy_full;
            ts_mulw #(.A_W(WR), .A_SIGNED(0), .B_W(WR), .B_SIGNED(0), .LAT(LAT_MUL)) u_yy (.clk(clk), .en(en), .a(yc_yy), .b(yn_yy), .p(yy_full));
            // Waiver: y_c y_n <= 1 fits WR bits, the sign bit is always 0
            /* verilator lint_off UNUSEDSIGNAL */
            wire signed [WR:0] yy_r;
            /* verilator lint_on UNUSEDSIGNAL */
            ts_narrow #(.IN_W(2 * WR + 1), .SHIFT(FR), .OUT_W(WR + 1)) u_rnd_yy (
                .clk(clk), .en(en), .din({1'b0, yy_full}), .dout(yy_r)
            );

            // ---- A'y = Y' y_c y_n 2^j_n, rounded: shift FK + FR - FI - j_n (level L_Y) ---------------------------
            wire signed [WM-1:0] ypn_y;
            wire [WR-1:0] yy_y;
            wire [K_W-1:0] kn_y;
            ts_delay #(.DATA_W(WM), .DEPTH(L_YIN - L_YPN)) u_ypn_y (.clk(clk), .en(en), .din(ypn), .dout(ypn_y));
            ts_delay #(.DATA_W(WR), .DEPTH(L_YIN - L_YY)) u_yy_y (.clk(clk), .en(en), .din(yy_r[WR-1:0]), .dout(yy_y));
            ts_delay #(.DATA_W(K_W), .DEPTH(L_YIN + LAT_MUL - L_RN - 1)) u_kn_y (.clk(clk), .en(en), .din(kn_q), .dout(kn_y));
            wire signed [PO_W-1:0] py;
            ts_mulw #(.A_W(WM), .B_W(WR), .B_SIGNED(0), .LAT(LAT_MUL)) u_py (.clk(clk), .en(en), .a(ypn_y), .b(yy_y), .p(py));
            ts_narrow_var #(.IN_W(PO_W), .SH_MIN(FK + FR - FI - J_MAX), .RANGE(RANGE), .OUT_W(W), .K_W(K_W)) u_rnd_oy (
                .clk(clk), .en(en), .din(py), .k(kn_y), .dout(oy)
            );

            // ---- A'z = A_N y_n 2^j_n: A_N rounded to sQ1.FM, then shift FM + FR - FI - j_n (level L_Z) ----------
            wire signed [WM-1:0] an_m, an_z;
            ts_narrow #(.IN_W(SUM_W), .SHIFT(2 * FI - FM), .OUT_W(WM)) u_rnd_an (.clk(clk), .en(en), .din(an), .dout(an_m));
            wire [WR-1:0] yn_z;
            wire [K_W-1:0] kn_z;
            ts_delay #(.DATA_W(WM), .DEPTH(L_ZIN - L_AN)) u_an_z (.clk(clk), .en(en), .din(an_m), .dout(an_z));
            ts_delay #(.DATA_W(WR), .DEPTH(L_ZIN - L_RN)) u_yn_z (.clk(clk), .en(en), .din(y_n), .dout(yn_z));
            ts_delay #(.DATA_W(K_W), .DEPTH(L_ZIN + LAT_MUL - L_RN - 1)) u_kn_z (.clk(clk), .en(en), .din(kn_q), .dout(kn_z));
            wire signed [PO_W-1:0] pz;
            ts_mulw #(.A_W(WM), .B_W(WR), .B_SIGNED(0), .LAT(LAT_MUL)) u_pz (.clk(clk), .en(en), .a(an_z), .b(yn_z), .p(pz));
            ts_narrow_var #(.IN_W(PO_W), .SH_MIN(FM + FR - FI - J_MAX), .RANGE(RANGE), .OUT_W(W), .K_W(K_W)) u_rnd_oz (
                .clk(clk), .en(en), .din(pz), .k(kn_z), .dout(oz)
            );
        end else if (FINE != 0) begin : g_fine
            // ---- e = |N|^2 - 1 = c^2 + Ny^2 - 1, exact, then rounded to EW bits (level L_E) --------------------
            wire signed [PW-1:0] qy, qy_d;
            ts_mulw #(.A_W(W), .B_W(W), .LAT(LAT_MUL)) u_qy (.clk(clk), .en(en), .a(ny), .b(ny), .p(qy));
            ts_delay #(.DATA_W(PW), .DEPTH(LAT_ADD)) u_qy_d (.clk(clk), .en(en), .din(qy), .dout(qy_d));
            wire [SUM_W-1:0] s2;
            ts_add #(.W(SUM_W)) u_s2 (.clk(clk), .en(en), .a({1'b0, c2}), .b({2'b0, qy_d}), .s(s2));
            localparam [SUM_W-1:0] ONE = {{(SUM_W - 2 * FI - 1) {1'b0}}, 1'b1, {(2 * FI) {1'b0}}};  // 1.0, 2 FI fraction bits
            wire signed [SUM_W-1:0] eps;
            ts_add #(.W(SUM_W), .SUB(1)) u_eps (.clk(clk), .en(en), .a(s2), .b(ONE), .s(eps));
            // rounded, then saturated in two steps (each range check a few bits: it is not on the
            // latency's path, and one check over all the bits the sum has was the core's slowest path)
            localparam integer EM_W = (EW + SUM_W - (2 * FI - FE)) / 2;
            wire signed [EM_W-1:0] e_m;
            wire signed [EW-1:0] e;
            ts_narrow #(.IN_W(SUM_W), .SHIFT(2 * FI - FE), .OUT_W(EM_W)) u_rnd_e (.clk(clk), .en(en), .din(eps), .dout(e_m));
            ts_narrow #(.IN_W(EM_W), .SHIFT(0), .OUT_W(EW)) u_sat_e (.clk(clk), .en(en), .din(e_m), .dout(e));

            // ---- y_cn = y_c (1 - e/2) = y_c - rnd(y_c e / 2**(FE + 1)), uQ1.FR (level L_YCN) ----------------------
            wire [WR-1:0] yc_ce;
            wire signed [EW-1:0] e_ce;
            ts_delay #(.DATA_W(WR), .DEPTH(L_CE - L_RC - 1)) u_yc_ce (.clk(clk), .en(en), .din(yc_q), .dout(yc_ce));
            ts_delay #(.DATA_W(EW), .DEPTH(L_CE - L_E)) u_e_ce (.clk(clk), .en(en), .din(e), .dout(e_ce));
            wire signed [WR+EW-1:0] yce;
            ts_mulw #(.A_W(WR), .A_SIGNED(0), .B_W(EW), .B_SIGNED(1), .LAT(LAT_MUL)) u_yce (.clk(clk), .en(en), .a(yc_ce), .b(e_ce), .p(yce));
            wire signed [WR:0] corr_y;
            ts_narrow #(.IN_W(WR + EW), .SHIFT(FE + 1), .OUT_W(WR + 1)) u_rnd_yce (.clk(clk), .en(en), .din(yce), .dout(corr_y));
            wire [WR-1:0] yc_s;
            ts_delay #(.DATA_W(WR), .DEPTH(LAT_MUL + LAT_NRW)) u_yc_s (.clk(clk), .en(en), .din(yc_ce), .dout(yc_s));
            // Waiver: y_c (1 - e/2) stays below 2: the top bit of the difference is always 0
            /* verilator lint_off UNUSEDSIGNAL */
            wire signed [WR:0] ycn_full;
            /* verilator lint_on UNUSEDSIGNAL */
            ts_add #(.W(WR + 1), .SUB(1)) u_ycn (.clk(clk), .en(en), .a({1'b0, yc_s}), .b(corr_y), .s(ycn_full));

            // ---- A'y = Y' y_cn, rounded (level L_Y) -----------------------------------------------------------
            wire signed [DN_W-1:0] ypn_y;
            wire [WR-1:0] ycn_y;
            ts_delay #(.DATA_W(DN_W), .DEPTH(L_YIN - L_YPN)) u_ypn_y (.clk(clk), .en(en), .din(ypn), .dout(ypn_y));
            ts_delay #(.DATA_W(WR), .DEPTH(L_YIN - L_YCN)) u_ycn_y (.clk(clk), .en(en), .din(ycn_full[WR-1:0]), .dout(ycn_y));
            wire signed [PD_W-1:0] py;
            ts_mulw #(.A_W(DN_W), .B_W(WR), .B_SIGNED(0), .LAT(LAT_MUL)) u_py (.clk(clk), .en(en), .a(ypn_y), .b(ycn_y), .p(py));
            ts_narrow #(.IN_W(PD_W), .SHIFT(SX), .OUT_W(W)) u_rnd_oy (.clk(clk), .en(en), .din(py), .dout(oy));

            // ---- A'z = A_N - rnd(A_N,r e / 2), 2 FI + 1 fraction bits, then rounded (level L_Z) ---------------------
            wire signed [AW-1:0] an_r, an_ae;
            wire signed [EW-1:0] e_ae;
            ts_narrow #(.IN_W(SUM_W), .SHIFT(2 * FI - FA), .OUT_W(AW)) u_rnd_anr (.clk(clk), .en(en), .din(an), .dout(an_r));
            ts_delay #(.DATA_W(AW), .DEPTH(L_AE - L_S2 - LAT_NRW)) u_an_ae (.clk(clk), .en(en), .din(an_r), .dout(an_ae));
            ts_delay #(.DATA_W(EW), .DEPTH(L_AE - L_E)) u_e_ae (.clk(clk), .en(en), .din(e), .dout(e_ae));
            wire signed [AW+EW-1:0] ae;
            ts_mulw #(.A_W(AW), .B_W(EW), .LAT(LAT_MUL)) u_ae (.clk(clk), .en(en), .a(an_ae), .b(e_ae), .p(ae));
            wire signed [CZ_W-1:0] corr_z;
            ts_narrow #(.IN_W(AW + EW), .SHIFT(FA + FE - 2 * FI), .OUT_W(CZ_W)) u_rnd_ae (
                .clk(clk), .en(en), .din(ae), .dout(corr_z)
            );
            wire signed [SUM_W-1:0] an_z;
            ts_delay #(.DATA_W(SUM_W), .DEPTH(L_AE + LAT_MUL + LAT_NRW - L_S2)) u_an_z (.clk(clk), .en(en), .din(an), .dout(an_z));
            wire signed [SUM_W:0] z_full;
            ts_add #(.W(SUM_W + 1), .SUB(1)) u_zf (
                .clk(clk), .en(en), .a({an_z, 1'b0}), .b({{(SUM_W + 1 - CZ_W) {corr_z[CZ_W-1]}}, corr_z}), .s(z_full)
            );
            ts_narrow #(.IN_W(SUM_W + 1), .SHIFT(FI + 1), .OUT_W(W)) u_rnd_oz (.clk(clk), .en(en), .din(z_full), .dout(oz));
        end else begin : g_unit_n
            // ---- A'y = Y' y_c, A'z = A_N rounded -----------------------------------------------------------
            wire [WR-1:0] yc_y;
            ts_delay #(.DATA_W(WR), .DEPTH(L_YIN - L_RC - 1)) u_yc_y (.clk(clk), .en(en), .din(yc_q), .dout(yc_y));
            wire signed [PD_W-1:0] py;
            ts_mulw #(.A_W(DN_W), .B_W(WR), .B_SIGNED(0), .LAT(LAT_MUL)) u_py (.clk(clk), .en(en), .a(ypn), .b(yc_y), .p(py));
            ts_narrow #(.IN_W(PD_W), .SHIFT(SX), .OUT_W(W)) u_rnd_oy (.clk(clk), .en(en), .din(py), .dout(oy));
            ts_narrow #(.IN_W(SUM_W), .SHIFT(FI), .OUT_W(W)) u_rnd_oz (.clk(clk), .en(en), .din(an), .dout(oz));
        end
    endgenerate

    // ---- the result: A'x, A'y, A'z aligned at L_RES -------------------------------------------------------------
    wire signed [W-1:0] ox_r, oy_r, oz_r;
    ts_delay #(.DATA_W(W), .DEPTH(L_RES - L_X)) u_ox_r (.clk(clk), .en(en), .din(ox), .dout(ox_r));
    ts_delay #(.DATA_W(W), .DEPTH(L_RES - L_Y)) u_oy_r (.clk(clk), .en(en), .din(oy), .dout(oy_r));
    ts_delay #(.DATA_W(W), .DEPTH(L_RES - L_Z)) u_oz_r (.clk(clk), .en(en), .din(oz), .dout(oz_r));
    assign res = {oz_r, oy_r, ox_r};
endmodule

`default_nettype wire
