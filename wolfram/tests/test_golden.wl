(* The benchmark's first 200 steps (sim.t_final = 0.1) against the golden head rows, every
   column k,t,q,q_ref,theta,J_hat,b_hat,error, within tolerance.trace_abs. *)
$testName = "test_golden";
Get[FileNameJoin[{DirectoryName[$InputFileName], "harness.wl"}]];

expect[31];  (* 17 single checks, 7 columns against the golden rows, 7 CSV columns read back *)
golden = Import[FileNameJoin[{$specDir, "golden", "benchmark.json"}], "JSON"];
head = getIn[golden, "head"];
cols = getIn[golden, "columns"];
tol = getIn[golden, "tolerance.trace_abs"];
check["golden columns", cols === {"k", "t", "q", "q_ref", "theta", "J_hat", "b_hat", "error"}, cols];
check["golden head has 201 rows", Length[head] == 201, Length[head]];

sc = FlexArmSet[FlexArmScenario[FileNameJoin[{$specDir, "scenarios", "json", "benchmark.json"}]],
  "sim.t_final", 0.1];
check["scenario loads", ListQ[sc], sc];

t0 = AbsoluteTime[];
res = FlexArmSimulate[sc];
elapsed = AbsoluteTime[] - t0;
Print["test_golden: 200 RK4 steps in ", elapsed, " s"];

tr = getIn[res, "trace"];
sm = getIn[res, "summary"];
check["summary status ok", getIn[sm, "status"] === "ok", getIn[sm, "status"]];
check["summary steps 200", getIn[sm, "steps"] === 200, getIn[sm, "steps"]];
check["stop_time 0.1", closeQ[getIn[sm, "stop_time"], 0.1, 1.*^-15], getIn[sm, "stop_time"]];

names = {"t", "q", "q_ref", "theta", "J_hat", "b_hat", "error"};
check["trace has 201 samples in every column",
  Map[Length[getIn[tr, #]] &, names] === Table[201, {7}], Map[Length[getIn[tr, #]] &, names]];

(* every row, every column: k against the row index, then the 7 value columns *)
check["k column is 0..200", head[[All, 1]] == Range[0, 200], head[[All, 1]]];
Do[
  With[{got = getIn[tr, names[[c]]], want = head[[All, c + 1]]},
    With[{diff = Abs[got - want]},
      With[{bad = Flatten[Position[Map[!(NumberQ[#] && # <= tol) &, diff], True]]},
        Print["test_golden: column ", names[[c]], ": max |got - golden| = ", Max[diff]];
        check["column " <> names[[c]] <> " within " <> ToString[tol] <> " at all 201 samples",
          bad === {},
          ToString[Length[bad]] <> " samples off, first k = " <> ToString[bad[[1]] - 1] <>
            ": got " <> FlexArmFormatNumber[got[[bad[[1]]]]] <> ", want " <>
            FlexArmFormatNumber[want[[bad[[1]]]]]]]]],
  {c, 7}];

(* the summary of the short run is the state of the last head row *)
last = head[[-1]];
check["J_hat_final = head J_hat(200)", closeQ[getIn[sm, "J_hat_final"], last[[6]], tol],
  getIn[sm, "J_hat_final"]];
check["b_hat_final = head b_hat(200)", closeQ[getIn[sm, "b_hat_final"], last[[7]], tol],
  getIn[sm, "b_hat_final"]];
check["q_final = head q(200)", closeQ[getIn[sm, "q_final"], last[[3]], tol], getIn[sm, "q_final"]];
check["theta_final = head theta(200)", closeQ[getIn[sm, "theta_final"], last[[5]], tol],
  getIn[sm, "theta_final"]];
errs = head[[All, 8]];
check["rms_error over the 201 samples", closeQ[getIn[sm, "rms_error"], Sqrt[Total[errs^2]/201], tol],
  getIn[sm, "rms_error"]];
check["max_abs_error over the 201 samples", closeQ[getIn[sm, "max_abs_error"], Max[Abs[errs]], tol],
  getIn[sm, "max_abs_error"]];

(* the CSV writer round-trips: read the numbers back and compare exactly *)
csv = FileNameJoin[{$TemporaryDirectory, "flexarm-wl-test-" <> ToString[$ProcessID], "trace.csv"}];
check["trace written", FlexArmWriteTrace[csv, res] === csv, csv];
lines = ReadList[csv, String];
check["CSV header", lines[[1]] === "t,q,q_ref,theta,J_hat,b_hat,error", lines[[1]]];
check["CSV has 202 lines", Length[lines] == 202, Length[lines]];
back = Map[FlexArmParseValue, StringSplit[Rest[lines], ","], {2}];
Do[
  With[{d = back[[All, c]] - getIn[tr, names[[c]]]},
    check["CSV column " <> names[[c]] <> " reads back bit for bit",
      Union[Map[# == 0 &, d]] === {True}, Select[d, # != 0 &]]],
  {c, 7}];
Quiet[DeleteFile[csv]]; Quiet[DeleteDirectory[DirectoryName[csv]]];

finish[];
