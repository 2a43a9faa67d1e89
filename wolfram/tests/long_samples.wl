(* Optional long check (not run by test.sh; about 7 minutes under Mathics3): the benchmark to
   t = 1.2 s (2400 steps) against the golden "samples" rows k = 0, 240, ..., 2400. *)
$testName = "long_samples";
Get[FileNameJoin[{DirectoryName[$InputFileName], "harness.wl"}]];
golden = Import[FileNameJoin[{$specDir, "golden", "benchmark.json"}], "JSON"];
tol = getIn[golden, "tolerance.trace_abs"];
samples = Select[getIn[golden, "samples"], #[[1]] <= 2400 &];
sc = FlexArmSet[FlexArmDefaultScenario[], "sim.t_final", 1.2];
t0 = AbsoluteTime[];
res = FlexArmSimulate[sc];
Print["long_samples: 2400 RK4 steps in ", AbsoluteTime[] - t0, " s"];
tr = getIn[res, "trace"];
names = {"t", "q", "q_ref", "theta", "J_hat", "b_hat", "error"};
expect[2 + 7 Length[samples]];
check["steps 2400", getIn[res, "summary.steps"] === 2400, getIn[res, "summary.steps"]];
check["2401 samples", Length[getIn[tr, "t"]] == 2401, Length[getIn[tr, "t"]]];
Scan[
  Function[row,
    Do[
      check["k=" <> ToString[row[[1]]] <> " " <> names[[c]],
        closeQ[getIn[tr, names[[c]]][[row[[1]] + 1]], row[[c + 1]], tol],
        "got " <> FlexArmFormatNumber[getIn[tr, names[[c]]][[row[[1]] + 1]]] <> ", want " <>
          FlexArmFormatNumber[row[[c + 1]]]],
      {c, 7}]],
  samples];
finish[];
