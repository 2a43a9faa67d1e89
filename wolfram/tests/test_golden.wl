(* The first steps of the benchmark (50, sim.t_final = 0.025) and of projection_active (all 200
   of the golden head, sim.t_final = 0.1: bounds that bind, b_hat reaches its upper bound 0.025
   within them) against the golden head rows, every column k,t,q,q_ref,theta,J_hat,b_hat,error,
   within tolerance.trace_abs; the summary of each short run; the benchmark's CSV (13 columns)
   read back bit for bit. Mathics3 takes 0.2-0.6 s of CPU a step here, so the benchmark's head is cut
   to 50 steps; the same RK4 step and law run all 200 in projection_active. *)
$testName = "test_golden";
Get[FileNameJoin[{DirectoryName[$InputFileName], "harness.wl"}]];

names = {"t", "q", "q_ref", "theta", "J_hat", "b_hat", "error"};

(* runs one scenario's head and checks it: 21 checks; gives the result *)
checkHead[scen_String, steps_Integer] :=
  Module[{golden, head, cols, tol, sc, res, elapsed, t0, tr, sm, last, errs, n = steps + 1},
    golden = Import[FileNameJoin[{$specDir, "golden", scen <> ".json"}], "JSON"];
    head = getIn[golden, "head"];
    cols = getIn[golden, "columns"];
    tol = getIn[golden, "tolerance.trace_abs"];
    check[scen <> ": golden columns", cols === {"k", "t", "q", "q_ref", "theta", "J_hat", "b_hat", "error"}, cols];
    check[scen <> ": golden head has 201 rows", Length[head] == 201, Length[head]];
    sc = FlexArmSet[FlexArmScenario[FileNameJoin[{$specDir, "scenarios", "json", scen <> ".json"}]],
      "sim.t_final", steps*5.*^-4];
    head = Take[head, n];
    check[scen <> ": scenario loads", ListQ[sc], sc];
    t0 = AbsoluteTime[];
    res = FlexArmSimulate[sc];
    elapsed = AbsoluteTime[] - t0;
    Print["test_golden: ", scen, ": ", steps, " RK4 steps in ", elapsed, " s"];
    tr = getIn[res, "trace"];
    sm = getIn[res, "summary"];
    check[scen <> ": summary status ok", getIn[sm, "status"] === "ok", getIn[sm, "status"]];
    check[scen <> ": summary steps " <> ToString[steps], getIn[sm, "steps"] === steps, getIn[sm, "steps"]];
    check[scen <> ": stop_time " <> ToString[steps*5.*^-4], closeQ[getIn[sm, "stop_time"], steps*5.*^-4, 1.*^-15],
      getIn[sm, "stop_time"]];
    check[scen <> ": trace has " <> ToString[n] <> " samples in every column",
      Map[Length[getIn[tr, #]] &, names] === Table[n, {7}], Map[Length[getIn[tr, #]] &, names]];
    (* every row, every column: k against the row index, then the 7 value columns *)
    check[scen <> ": k column is 0.." <> ToString[steps], head[[All, 1]] == Range[0, steps], head[[All, 1]]];
    Do[
      With[{got = getIn[tr, names[[c]]], want = head[[All, c + 1]]},
        With[{diff = Abs[got - want]},
          With[{bad = Flatten[Position[Map[!(NumberQ[#] && # <= tol) &, diff], True]]},
            Print["test_golden: ", scen, ": column ", names[[c]], ": max |got - golden| = ", Max[diff]];
            check[scen <> ": column " <> names[[c]] <> " within " <> ToString[tol] <> " at all " <> ToString[n] <> " samples",
              bad === {},
              ToString[Length[bad]] <> " samples off, first k = " <> ToString[bad[[1]] - 1] <>
                ": got " <> FlexArmFormatNumber[got[[bad[[1]]]]] <> ", want " <>
                FlexArmFormatNumber[want[[bad[[1]]]]]]]]],
      {c, 7}];
    (* the summary of the short run is the state of the last head row *)
    last = head[[-1]];
    check[scen <> ": J_hat_final = head J_hat(last)", closeQ[getIn[sm, "J_hat_final"], last[[6]], tol],
      getIn[sm, "J_hat_final"]];
    check[scen <> ": b_hat_final = head b_hat(last)", closeQ[getIn[sm, "b_hat_final"], last[[7]], tol],
      getIn[sm, "b_hat_final"]];
    check[scen <> ": q_final = head q(last)", closeQ[getIn[sm, "q_final"], last[[3]], tol], getIn[sm, "q_final"]];
    check[scen <> ": theta_final = head theta(last)", closeQ[getIn[sm, "theta_final"], last[[5]], tol],
      getIn[sm, "theta_final"]];
    errs = head[[All, 8]];
    check[scen <> ": rms_error over the " <> ToString[n] <> " samples", closeQ[getIn[sm, "rms_error"], Sqrt[Total[errs^2]/n], tol],
      getIn[sm, "rms_error"]];
    check[scen <> ": max_abs_error over the " <> ToString[n] <> " samples", closeQ[getIn[sm, "max_abs_error"], Max[Abs[errs]], tol],
      getIn[sm, "max_abs_error"]];
    {res, head}];

expect[21];
res = checkHead["benchmark", 50][[1]];
tr = getIn[res, "trace"];

expect[22];
{pres, phead} = checkHead["projection_active", 200];
(* the bound binds inside the head: b_hat sits on its upper bound 0.025, exactly (the clamp) *)
pb = getIn[getIn[pres, "trace"], "b_hat"];
check["projection_active: b_hat held at exactly 0.025 for the last " <> ToString[Count[pb, 0.025]] <> " samples",
  Count[pb, 0.025] >= 20 && pb[[-1]] === 0.025 && Count[phead[[All, 7]], 0.025] == Count[pb, 0.025],
  {Count[pb, 0.025], Count[phead[[All, 7]], 0.025]}];

(* the CSV writer round-trips: read the numbers back and compare exactly, all 13 columns *)
cols13 = Map[First, tr];
expect[4 + 13];
check["13 trace columns", Length[cols13] == 13 && Take[cols13, 7] === names, cols13];
csv = FileNameJoin[{$TemporaryDirectory, "flexarm-wl-test-" <> ToString[$ProcessID], "trace.csv"}];
check["trace written", FlexArmWriteTrace[csv, res] === csv, csv];
lines = ReadList[csv, String];
check["CSV header", lines[[1]] === StringRiffle[cols13, ","], lines[[1]]];
check["CSV has 52 lines", Length[lines] == 52, Length[lines]];
(* read back with the package's exact decimal reader (what FlexArmParseValue gives a number, without
   its TOML grammar, about 0.05 s a value under Mathics3) *)
back = Map[FlexArm`Private`parseNumber, StringSplit[Rest[lines], ","], {2}];
Do[
  With[{d = back[[All, c]] - getIn[tr, cols13[[c]]]},
    check["CSV column " <> cols13[[c]] <> " reads back bit for bit",
      Union[Map[# == 0 &, d]] === {True}, Select[d, # != 0 &]]],
  {c, 13}];
Quiet[DeleteFile[csv]]; Quiet[DeleteDirectory[DirectoryName[csv]]];

finish[];
