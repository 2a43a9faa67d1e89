(* Unit checks: projection and clamp, the reference, the closed-loop right-hand side, one RK4
   step with its clamp, the elastic frequency closed form, %.17g formatting, the stopping rules
   (safety limit and divergence) and the summary JSON. *)
$testName = "test_units";
Get[FileNameJoin[{DirectoryName[$InputFileName], "harness.wl"}]];
Get[FileNameJoin[{DirectoryName[$InputFileName], "format_cases.wl"}]];

tol = 1.*^-12;
def = FlexArmDefaultScenario[];

(* ---- projection: 0 if (v <= lo and r < 0) or (v >= hi and r > 0), else r ---- *)
projCases = {
  (* v, r, lo, hi, expected *)
  {0.5, 1., 0., 1., 1.}, {0.5, -1., 0., 1., -1.},       (* inside: r *)
  {0., -1., 0., 1., 0.}, {0., 1., 0., 1., 1.},          (* at lo: only a decrease is stopped *)
  {-0.1, -1., 0., 1., 0.}, {-0.1, 2., 0., 1., 2.},      (* below lo *)
  {1., 1., 0., 1., 0.}, {1., -1., 0., 1., -1.},         (* at hi: only an increase is stopped *)
  {1.2, 3., 0., 1., 0.}, {1.2, -3., 0., 1., -3.},       (* above hi *)
  {0., 0., 0., 1., 0.}, {1., 0., 0., 1., 0.},           (* r = 0 *)
  {0.3, 1., 0.3, 0.3, 0.}, {0.3, -1., 0.3, 0.3, 0.}     (* lo = hi: frozen *)
};
expect[Length[projCases]];
Do[
  With[{c = projCases[[i]]},
    check["Proj(" <> ToString[c[[1]]] <> ", " <> ToString[c[[2]]] <> ", [" <> ToString[c[[3]]] <> ", " <>
        ToString[c[[4]]] <> "])",
      FlexArmProjection[c[[1]], c[[2]], {c[[3]], c[[4]]}] == c[[5]],
      "got " <> ToString[FlexArmProjection[c[[1]], c[[2]], {c[[3]], c[[4]]}]] <> ", want " <> ToString[c[[5]]]]],
  {i, Length[projCases]}];

clampCases = {{0.5, 0., 1., 0.5}, {-1., 0., 1., 0.}, {2., 0., 1., 1.}, {0., 0., 1., 0.}, {1., 0., 1., 1.},
  {0.7, 0.3, 0.3, 0.3}};
expect[Length[clampCases]];
Do[
  With[{c = clampCases[[i]]},
    check["Clamp(" <> ToString[c[[1]]] <> ", [" <> ToString[c[[2]]] <> ", " <> ToString[c[[3]]] <> "])",
      FlexArmClamp[c[[1]], {c[[2]], c[[3]]}] == c[[4]], ToString[FlexArmClamp[c[[1]], {c[[2]], c[[3]]}]]]],
  {i, Length[clampCases]}];

(* ---- reference ---- *)
expect[9];
r0 = FlexArmReference[def, 0.];
check["q_d(0) = 0", r0[[1]] == 0, r0];
check["q_d'(0) = 0.5*1.2 + 0.2*0.4", closeQ[r0[[2]], 0.68, tol], r0];
check["q_d''(0) = 0", r0[[3]] == 0, r0];
refSc = FlexArmScenario[{"reference" -> {"amplitudes" -> {0.5, 0.2}, "frequencies" -> {1.2, 0.4},
  "phases" -> {0.3, -1.}, "offset" -> 0.1}}];
t = 0.7;
want = {0.1 + 0.5 Sin[1.2 t + 0.3] + 0.2 Sin[0.4 t - 1.], 0.5 1.2 Cos[1.2 t + 0.3] + 0.2 0.4 Cos[0.4 t - 1.],
  -0.5 1.2^2 Sin[1.2 t + 0.3] - 0.2 0.4^2 Sin[0.4 t - 1.]};
got = FlexArmReference[refSc, t];
check["reference with phases and offset", And @@ MapThread[closeQ[#1, #2, tol] &, {got, want}], {got, want}];
check["empty phases mean zero phases",
  FlexArmReference[def, 1.3] == FlexArmReference[FlexArmSet[def, "reference.phases", {0., 0.}], 1.3],
  {FlexArmReference[def, 1.3], FlexArmReference[FlexArmSet[def, "reference.phases", {0., 0.}], 1.3]}];
setSc = FlexArmScenario[{"reference" -> {"amplitudes" -> {}, "frequencies" -> {}, "offset" -> 0.5}}];
check["no sines: q_d = offset", FlexArmReference[setSc, 2.] == {0.5, 0., 0.}, FlexArmReference[setSc, 2.]];
check["reference at t = 1 (benchmark)",
  closeQ[FlexArmReference[def, 1.][[1]], 0.5 Sin[1.2] + 0.2 Sin[0.4], tol], FlexArmReference[def, 1.]];
check["q_d' at t = 1 (benchmark)",
  closeQ[FlexArmReference[def, 1.][[2]], 0.6 Cos[1.2] + 0.08 Cos[0.4], tol], FlexArmReference[def, 1.]];
check["q_d'' at t = 1 (benchmark)",
  closeQ[FlexArmReference[def, 1.][[3]], -0.72 Sin[1.2] - 0.032 Sin[0.4], tol], FlexArmReference[def, 1.]];

(* ---- the closed loop at t = 0 from rest, by hand:
   q_d' = 0.68, q_dot_r = 0.68, q_ddot_r = 2.04, s = -0.68, tau_s = 0,
   tau_s_d = 0.18*2.04 + 0.02*0.68 + 5*0.68 = 3.7808, theta_d = 0.09452,
   u = 120*0.09452 + 4*0.68 = 14.0624, theta_ddot = 14.0624/0.05 = 281.248,
   J_hat' = -0.4*2.04*(-0.68) = 0.55488, b_hat' = -0.15*0.68*(-0.68) = 0.06936 ---- *)
x0 = {0., 0., 0., 0., 0.18, 0.02};
dx = FlexArmDynamics[def, 0., x0];
expect[6];
check["dynamics has 6 entries", Length[dx] == 6, dx];
check["dynamics at rest", And @@ MapThread[closeQ[#1, #2, 1.*^-10] &, {dx, {0., 0., 0., 281.248, 0.55488, 0.06936}}], dx];
(* a state with every term active *)
x1 = {0.1, -0.2, 0.15, 0.3, 0.25, 0.05};
With[{rr = FlexArmReference[def, 0.4], q = 0.1, qd = -0.2, th = 0.15, thd = 0.3, jh = 0.25, bh = 0.05},
  With[{e = q - rr[[1]], ed = qd - rr[[2]]},
    With[{qdr = rr[[2]] - 3 e, qddr = rr[[3]] - 3 ed},
      With[{s = qd - qdr, ts = 40 (th - q)},
        With[{tsd = jh qddr + bh qdr - 5 s},
          With[{u = ts - 120 (th - (q + tsd/40)) - 4 (thd - qdr)},
            wantDx = {qd, (ts - 0.08 qd)/0.35, thd, (u - 0.03 thd - ts)/0.05, -0.4 qddr s, -0.15 qdr s}]]]]]];
gotDx = FlexArmDynamics[def, 0.4, x1];
check["dynamics, general state", And @@ MapThread[closeQ[#1, #2, 1.*^-10] &, {gotDx, wantDx}], {gotDx, wantDx}];
(* projection inside the dynamics: J_hat at its upper bound with an increasing rate is held *)
hiSc = FlexArmScenario[{"adaptation" -> {"J_bounds" -> {0.05, 0.18}, "b_bounds" -> {0., 0.02}}}];
dxHi = FlexArmDynamics[hiSc, 0., x0];
check["J_hat' = 0 at J_hat = hi, rate > 0", dxHi[[5]] == 0, dxHi];
check["b_hat' = 0 at b_hat = hi, rate > 0", dxHi[[6]] == 0, dxHi];
loSc = FlexArmScenario[{"adaptation" -> {"J_bounds" -> {0.18, 2.}}}];
check["J_hat' passes at J_hat = lo, rate > 0", closeQ[FlexArmDynamics[loSc, 0., x0][[5]], 0.55488, 1.*^-10],
  FlexArmDynamics[loSc, 0., x0]];

(* ---- one RK4 step, and the clamp after it ---- *)
golden = Import[FileNameJoin[{$specDir, "golden", "benchmark.json"}], "JSON"];
row1 = getIn[golden, "head"][[2]];
x1s = FlexArmRK4Step[def, 0., x0];
expect[7];
check["RK4 step from rest = golden k=1 (q, theta, J_hat, b_hat)",
  And @@ MapThread[closeQ[#1, #2, 1.*^-15] &, {x1s[[{1, 3, 5, 6}]], row1[[{3, 5, 6, 7}]]}],
  {x1s, row1}];
check["RK4 step with explicit dt", FlexArmRK4Step[def, 0., x0, 5.*^-4] == x1s, ""];
clSc = FlexArmScenario[{"adaptation" -> {"J_bounds" -> {0.05, 0.1801}, "b_bounds" -> {0., 0.02001}}}];
x1c = FlexArmRK4Step[clSc, 0., x0];
check["J_hat clamped to hi after the step", x1c[[5]] == 0.1801, x1c];
check["b_hat clamped to hi after the step", x1c[[6]] == 0.02001, x1c];
check["the clamped step is otherwise a step", Length[x1c] == 6 && And @@ Map[NumberQ, x1c], x1c];
lowSc = FlexArmScenario[{"adaptation" -> {"J_bounds" -> {0.05, 2.}, "gamma_J" -> 0.},
  "initial" -> {"J_hat" -> 0.05}}];
check["gamma_J = 0 freezes J_hat", FlexArmRK4Step[lowSc, 0., {0., 0., 0., 0., 0.05, 0.02}][[5]] == 0.05, ""];
(* the clamp itself, on a state outside the bounds: a step from J_hat below lo comes back to lo *)
check["a state below J lo is clamped to lo",
  FlexArmRK4Step[FlexArmScenario[{"adaptation" -> {"gamma_J" -> 0.}}], 0., {0., 0., 0., 0., 0.01, 0.02}][[5]] == 0.05,
  ""];

(* ---- elastic frequency ---- *)
expect[5];
we = FlexArmElasticFrequency[def];
check["omega_e = Sqrt[K (1/J_m + 1/J_l)] (benchmark)", closeQ[we, Sqrt[40. (1/0.05 + 1/0.35)], 1.*^-12], we];
check["omega_e = 30.2371578... rad/s", closeQ[we, 30.237157840738178, 1.*^-12], we];
(* the non-zero eigenvalue of M^-1 K_s of the free two-inertia system is omega_e^2 *)
ev = Eigenvalues[{{40./0.35, -40./0.35}, {-40./0.05, 40./0.05}}];
check["omega_e^2 is the eigenvalue of the two-inertia system", closeQ[Max[ev], we^2, 1.*^-9 we^2], {ev, we^2}];
soft = FlexArmScenario[FileNameJoin[{$specDir, "scenarios", "json", "soft_joint.json"}]];
check["omega_e of soft_joint", closeQ[FlexArmElasticFrequency[soft],
  Sqrt[getIn[soft, "plant.stiffness"] (1/getIn[soft, "plant.motor_inertia"] + 1/getIn[soft, "plant.link_inertia"])], 1.*^-12],
  FlexArmElasticFrequency[soft]];
(* the dt rule is dt <= 2 pi / (20 omega_e): just below passes, just above fails *)
dtMax = 2. Pi/(20. we);
check["dt rule at its limit",
  ListQ[FlexArmScenario[{"sim" -> {"dt" -> dtMax (1 - 1.*^-9), "t_final" -> 100 dtMax (1 - 1.*^-9)}}]] &&
  Quiet[FlexArmScenario[{"sim" -> {"dt" -> dtMax (1 + 1.*^-6), "t_final" -> 100 dtMax (1 + 1.*^-6)}}]] === $Failed &&
  StringContainsQ[$FlexArmLastError, "sim.dt"], $FlexArmLastError];

(* ---- %.17g ---- *)
expect[Length[$formatCases]];
Do[
  With[{v = FlexArmParseValue[$formatCases[[i, 1]]], want = $formatCases[[i, 2]]},
    check["%.17g of " <> $formatCases[[i, 1]], FlexArmFormatNumber[v] === want,
      "got " <> FlexArmFormatNumber[v] <> ", want " <> want]],
  {i, Length[$formatCases]}];

(* ---- stopping: the safety limit, against the golden head ---- *)
head = getIn[golden, "head"];
lim = 0.02;
kStop = First[Select[Range[0, 200], Abs[head[[# + 1, 5]] - head[[# + 1, 3]]] > lim &]];
Print["test_units: |theta - q| first exceeds 0.02 at k = ", kStop];
res = FlexArmSimulate[FlexArmSet[def, {"sim.t_final" -> 0.1, "limits.max_deflection" -> lim}]];
sm = getIn[res, "summary"];
expect[9];
check["limit: status deflection_limit", getIn[sm, "status"] === "deflection_limit", getIn[sm, "status"]];
check["limit: reason names max_deflection", StringContainsQ[getIn[sm, "reason"], "max_deflection"], getIn[sm, "reason"]];
check["limit: stop_time is the failing sample's time", closeQ[getIn[sm, "stop_time"], kStop 5.*^-4, 1.*^-15],
  getIn[sm, "stop_time"]];
check["limit: steps = samples - 1", getIn[sm, "steps"] === kStop - 1, getIn[sm, "steps"]];
check["limit: trace ends with the last sample that passed", Length[getIn[res, "trace.t"]] == kStop,
  Length[getIn[res, "trace.t"]]];
check["limit: last trace row = golden row k-1",
  closeQ[getIn[res, "trace.theta"][[-1]], head[[kStop, 5]], 1.*^-9] && closeQ[getIn[res, "trace.q"][[-1]], head[[kStop, 3]], 1.*^-9],
  ""];
check["limit: final state = last sample", getIn[sm, "J_hat_final"] == getIn[res, "trace.J_hat"][[-1]] &&
  getIn[sm, "theta_final"] == getIn[res, "trace.theta"][[-1]], ""];
check["limit: the cross-language test's sample (k = 29)", kStop == 29, kStop];
check["limit: rms over the samples kept", closeQ[getIn[sm, "rms_error"],
  Sqrt[Total[head[[1 ;; kStop, 8]]^2]/kStop], 1.*^-9], getIn[sm, "rms_error"]];

(* ---- stopping: divergence (k_pm = 1e100 overflows in the second step, as in plain IEEE) ---- *)
resD = FlexArmSimulate[FlexArmSet[def, {"sim.t_final" -> 0.1, "controller.k_pm" -> 1.*^100}]];
smD = getIn[resD, "summary"];
expect[5];
check["diverged: status", getIn[smD, "status"] === "diverged", getIn[smD, "status"]];
check["diverged: reason", getIn[smD, "reason"] === "non-finite state", getIn[smD, "reason"]];
check["diverged: stop_time 0.001 (second step)", closeQ[getIn[smD, "stop_time"], 0.001, 1.*^-15], getIn[smD, "stop_time"]];
check["diverged: steps 1, two samples", getIn[smD, "steps"] === 1 && Length[getIn[resD, "trace.t"]] == 2,
  {getIn[smD, "steps"], Length[getIn[resD, "trace.t"]]}];
check["diverged: the summary is finite", And @@ Map[NumberQ, Map[getIn[smD, #] &,
  {"rms_error", "max_abs_error", "J_hat_final", "b_hat_final", "q_final", "q_dot_final", "theta_final", "theta_dot_final"}]], smD];

(* ---- summary JSON ---- *)
js = FlexArmSummaryJSON[res];
jsFile = FileNameJoin[{$TemporaryDirectory, "flexarm-wl-units-" <> ToString[$ProcessID], "summary.json"}];
expect[3];
check["summary written", FlexArmWriteSummary[jsFile, res] === jsFile, jsFile];
back = Import[jsFile, "JSON"];
check["summary JSON keys in order", Map[First, back] === {"status", "reason", "stop_time", "steps", "rms_error",
  "max_abs_error", "J_hat_final", "b_hat_final", "q_final", "q_dot_final", "theta_final", "theta_dot_final"},
  Map[First, back]];
check["summary JSON values read back", getIn[back, "steps"] === kStop - 1 && getIn[back, "status"] === "deflection_limit" &&
  getIn[back, "J_hat_final"] - getIn[sm, "J_hat_final"] == 0, back];
Quiet[DeleteFile[jsFile]]; Quiet[DeleteDirectory[DirectoryName[jsFile]]];

finish[];
