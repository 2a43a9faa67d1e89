(* The pieces behind the command line (spec/CLI.md): --set KEY=VALUE read as a TOML value, the
   key rules, the trace-size limit, the 13 trace columns recorded at (t_k, x_k), non-finite
   numbers spelled nan/inf/-inf, and the resolved scenario as JSON. *)
$testName = "test_cli_values";
Get[FileNameJoin[{DirectoryName[$InputFileName], "harness.wl"}]];

(* ---- VALUE as a TOML value; anything else is the bare string ---- *)
pv = FlexArmParseValue;
valueCases = {
  {"10", 10}, {" 1e-3 ", 0.001}, {"-2.5E+2", -250.}, {"1_000", 1000}, {"0x1F", 31}, {"+7", 7},
  {"[0.05, 2.0]", {0.05, 2.}}, {"[ 0.1 , 2 ]", {0.1, 2}}, {"[]", {}}, {"[1, 2,]", {1, 2}},
  {"[[1], [2]]", {{1}, {2}}}, {"\"text\"", "text"}, {"'lit'", "lit"}, {"\"a\\\"b\"", "a\"b"},
  {"true", True}, {"false", False}, {"True", "True"}, {"10 abc", "10 abc"}, {"my_run", "my_run"},
  {".5", ".5"}, {"5.", "5."}, {"inf", Infinity}, {"+inf", Infinity},
  {"-inf", -Infinity}, {"nan", Indeterminate}, {"1e-400", 0.},
  {"100000000000000000000", 100000000000000000000},
  (* as TOML reads v = VALUE: a comment after it, an array over lines, multi-line strings, a date
     (a value of no key's type), a second key (then no TOML value), no recursion limit *)
  {"1 # c", 1}, {"[0.5, # x\n 0.2]", {0.5, 0.2}}, {"\"\"\"x\"\"\"", "x"}, {"'''x'''", "x"}, {"1\nw = 2", "1\nw = 2"},
  {"1979-05-27", FlexArm`Private`tomlDate["1979-05-27"]}, {"1979-13-45", "1979-13-45"}, {"01", "01"},
  {"{a=1, a=2}", "{a=1, a=2}"}, {"{a=1,\nb=2}", "{a=1,\nb=2}"}, {"\"\\ud800\"", "\"\\ud800\""},
  {StringJoin[Table["[", 40], Table["]", 40]], Nest[List, {}, 39]},
  {StringJoin[Table["[", 40], "x", Table["]", 40]], StringJoin[Table["[", 40], "x", Table["]", 40]]}};
expect[Length[valueCases] + 3];
Do[
  With[{got = pv[valueCases[[i, 1]]], want = valueCases[[i, 2]]},
    check["TOML value " <> valueCases[[i, 1]], got === want, ToString[InputForm[got]]]],
  {i, Length[valueCases]}];
check["1e400 is not a finite double", !(Abs[pv["1e400"]] <= $MaxMachineNumber), InputForm[pv["1e400"]]];
check["an inline table is a table", Head[pv["{stiffness=10}"]] === FlexArm`Private`tomlInlineTable, InputForm[pv["{stiffness=10}"]]];
check["0.1 is the double 0.1", pv["0.1"] - 0.1 == 0, pv["0.1"]];

(* ---- KEY rules ---- *)
sr = FlexArmSetRule;
ruleOK = {{"plant.stiffness=10", {"plant.stiffness", 10}}, {" plant.stiffness = 12 ", {"plant.stiffness", 12}},
  {"name=my_run", {"name", "my_run"}}, {"description = \"a b\"", {"description", "a b"}},
  {"plant.stiffness=10 abc", {"plant.stiffness", "10 abc"}}, {"reference.phases=[]", {"reference.phases", {}}},
  {"a=b.c=1", $Failed}};
ruleBad = {{"plant={stiffness=10}", "plant: set one key, such as plant.stiffness"},
  {"sensing=1", "sensing: set one key, such as sensing.link_counts"},
  {"plant.stiffness.x=1", "plant.stiffness.x: must be a key such as plant.stiffness or name"},
  {".x=1", ".x: must be a key such as plant.stiffness or name"},
  {"x.=1", "x.: must be a key such as plant.stiffness or name"},
  {"foo=1", "foo: must be a key such as plant.stiffness or name"},
  {"=1", "(empty key): must be a key such as plant.stiffness or name"},
  {"plant.stiffness", "plant.stiffness: must be KEY=VALUE, such as plant.stiffness=10"},
  {"description=" <> StringJoin[Table["[", 64], Table["]", 64]], "description: the value is nested deeper than 64 levels"}};
expect[Length[ruleOK] + Length[ruleBad]];
Do[check["--set " <> ruleOK[[i, 1]], sr[ruleOK[[i, 1]]] === ruleOK[[i, 2]], InputForm[sr[ruleOK[[i, 1]]]]], {i, Length[ruleOK]}];
Do[$FlexArmLastError = "";
  check["--set " <> ruleBad[[i, 1]] <> " rejected", sr[ruleBad[[i, 1]]] === $Failed && $FlexArmLastError === ruleBad[[i, 2]],
    $FlexArmLastError], {i, Length[ruleBad]}];

(* ---- the values reach validation with the CLI's messages ---- *)
base = FlexArmDefaultScenario[];
setMsg[k_, v_String] := (Quiet[FlexArmSet[base, k, pv[v]]]; $FlexArmLastError);
expect[7];
check["10 abc", setMsg["plant.stiffness", "10 abc"] === "plant.stiffness: must be a number (got '10 abc')", $FlexArmLastError];
check["1e400", setMsg["plant.stiffness", "1e400"] === "plant.stiffness: must be a finite number", $FlexArmLastError];
check["nan", setMsg["plant.stiffness", "nan"] === "plant.stiffness: must be a finite number", $FlexArmLastError];
check["2^53 + 1", setMsg["plant.stiffness", "9007199254740993"] ===
  "plant.stiffness: must be an integer of magnitude at most 2^53", $FlexArmLastError];
check["an inline table for a number", setMsg["plant.stiffness", "{a=1}"] === "plant.stiffness: must be a number", $FlexArmLastError];
check["an inline table for a list", setMsg["reference.phases", "{}"] === "reference.phases: must be a list of numbers", $FlexArmLastError];
check["the last of one key wins", getIn[FlexArmSet[base, {"plant.stiffness" -> 10, "plant.stiffness" -> 12}], "plant.stiffness"] == 12., ""];

(* ---- the step and trace limits ---- *)
expect[3];
check["N + 1 > 10,000,001 samples is refused with the size",
  FlexArmValidate[{"sim" -> {"dt" -> 0.0005, "t_final" -> 5000.0005}}] ===
    {"sim.t_final", "the trace would hold 10000002 samples (13 columns, 1040 MB at 8 bytes a number), more than 10000001"},
  InputForm[FlexArmValidate[{"sim" -> {"dt" -> 0.0005, "t_final" -> 5000.0005}}]]];
check["N = 10,000,000 passes", FlexArmValidate[{"sim" -> {"dt" -> 0.0005, "t_final" -> 5000.}}] === Null,
  InputForm[FlexArmValidate[{"sim" -> {"dt" -> 0.0005, "t_final" -> 5000.}}]]];
check["N > 50,000,000 is the step limit", FlexArmValidate[{"sim" -> {"dt" -> 0.0001, "t_final" -> 6000.}}][[1]] === "sim.t_final", ""];

(* ---- 13 columns, recorded at (t_k, x_k) with q_d(t_k), against the formulas of SEMANTICS.md ---- *)
sc = FlexArmSet[FlexArmScenario[FileNameJoin[{$specDir, "scenarios", "json", "soft_joint.json"}]], "sim.t_final", 0.002];
res = FlexArmSimulate[sc];
tr = getIn[res, "trace"];
cols13 = {"t", "q", "q_ref", "theta", "J_hat", "b_hat", "error", "q_dot", "theta_dot", "filtered_error",
  "elastic_torque", "desired_torque", "motor_torque"};
expect[3 + 5];
check["13 columns in the order of spec/CLI.md", Map[First, tr] === cols13, Map[First, tr]];
check["5 samples in every column", Union[Map[Length[#[[2]]] &, tr]] === {5}, Map[Length[#[[2]]] &, tr]];
check["q_dot, theta_dot of the last sample are the summary's",
  getIn[tr, "q_dot"][[-1]] === getIn[res, "summary.q_dot_final"] && getIn[tr, "theta_dot"][[-1]] === getIn[res, "summary.theta_dot_final"], ""];
{kK, lam, ks, kpm, kdm} = Map[getIn[sc, #] &, {"plant.stiffness", "controller.lambda", "controller.k_s", "controller.k_pm", "controller.k_dm"}];
Do[
  With[{t = getIn[tr, "t"][[i]], q = getIn[tr, "q"][[i]], qd = getIn[tr, "q_dot"][[i]], th = getIn[tr, "theta"][[i]],
        thd = getIn[tr, "theta_dot"][[i]], jh = getIn[tr, "J_hat"][[i]], bh = getIn[tr, "b_hat"][[i]]},
    With[{r = FlexArmReference[sc, t]},
      With[{e = q - r[[1]], qdr = r[[2]] - lam (q - r[[1]]), qddr = r[[3]] - lam (qd - r[[2]])},
        With[{s = qd - qdr, taus = kK (th - q)},
          With[{tsd = jh qddr + bh qdr - ks s},
            With[{u = taus - kpm (th - (q + tsd/kK)) - kdm (thd - qdr)},
              check["sample " <> ToString[i - 1] <> ": s, tau_s, tau_s_d, u",
                closeQ[getIn[tr, "filtered_error"][[i]], s, 1.*^-12] && closeQ[getIn[tr, "elastic_torque"][[i]], taus, 1.*^-12] &&
                closeQ[getIn[tr, "desired_torque"][[i]], tsd, 1.*^-12] && closeQ[getIn[tr, "motor_torque"][[i]], u, 1.*^-11],
                {getIn[tr, "motor_torque"][[i]], u}]]]]]]],
  {i, 5}];

(* ---- the CSV: header, 13 fields a row, non-finite numbers as nan, inf, -inf ---- *)
csv = FileNameJoin[{$TemporaryDirectory, "flexarm-wl-cli-values-" <> ToString[$ProcessID], "trace.csv"}];
odd = {"trace" -> Map[# -> If[# === "motor_torque", {Indeterminate, Infinity, -Infinity, Overflow[], 1.5},
  getIn[tr, #]] &, cols13], "summary" -> getIn[res, "summary"]};
expect[5];
check["trace written", FlexArmWriteTrace[csv, odd] === csv, csv];
lines = ReadList[csv, String];
check["CSV header of 13 columns", lines[[1]] === StringRiffle[cols13, ","], lines[[1]]];
check["13 fields in every row", Union[Map[Length[StringSplit[#, ","]] &, lines]] === {13}, lines];
check["nan, inf, -inf", Map[Last[StringSplit[#, ","]] &, Rest[lines]] === {"nan", "inf", "-inf", "inf", "1.5"},
  Map[Last[StringSplit[#, ","]] &, Rest[lines]]];
check["the summary writes a non-finite figure as null",
  StringContainsQ[FlexArmSummaryJSON[{"summary" -> {"rms_error" -> Indeterminate, "steps" -> 1}}], "\"rms_error\": null"], ""];
Quiet[DeleteFile[csv]]; Quiet[DeleteDirectory[DirectoryName[csv]]];

(* ---- scenario show: JSON that reads back to the same scenario ---- *)
js = FlexArmScenarioJSON[FlexArmScenario[{}]];
jsFile = FileNameJoin[{$TemporaryDirectory, "flexarm-wl-show-" <> ToString[$ProcessID] <> ".json"}];
Export[jsFile, js, "Text"];
expect[3];
check["show: shortest numbers", StringContainsQ[js, "\"link_inertia\": 0.35,"] && StringContainsQ[js, "\"J_bounds\": [0.05, 2.0]"], js];
check["show: the JSON reads back to the same scenario", FlexArmScenario[jsFile] === FlexArmScenario[{}], ""];
check["show: shortest forms of awkward numbers", Map[FlexArm`Private`shortestNumber, {0.1, 1/3., 5.*^-4, 1.*^16, 0.30000000000000004}] ===
  {"0.1", "0.3333333333333333", "0.0005", "1e+16", "0.30000000000000004"},
  Map[FlexArm`Private`shortestNumber, {0.1, 1/3., 5.*^-4, 1.*^16, 0.30000000000000004}]];
Quiet[DeleteFile[jsFile]];

finish[];
