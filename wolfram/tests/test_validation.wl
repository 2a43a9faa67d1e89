(* Scenario loading and validation: every case of spec/invalid/cases.json is rejected with a
   message naming its key; the spec scenarios load and equal their resolved JSON; the embedded
   defaults equal the schema's; overrides and command-line values. *)
$testName = "test_validation";
Get[FileNameJoin[{DirectoryName[$InputFileName], "harness.wl"}]];

(* ---- invalid cases ---- *)
(* plain Do loops over globals: nested Scan/Function/With bodies can trip Mathics3's
   $IterationLimit and be cut short *)
cases = getIn[Import[FileNameJoin[{$specDir, "invalid", "cases.json"}], "JSON"], "cases"];
expect[1]; check["cases.json has cases", Length[cases] >= 20, Length[cases]];
expect[3 Length[cases]];
Do[
  cname = getIn[cases[[i]], "name"]; ckey = getIn[cases[[i]], "key"]; cov = getIn[cases[[i]], "overlay"];
  $FlexArmLastError = "";
  cres = Quiet[FlexArmScenario[cov]];
  cval = FlexArmValidate[cov];
  check["invalid/" <> cname <> " rejected", cres === $Failed, "accepted: " <> ToString[InputForm[cov]]];
  check["invalid/" <> cname <> " message names " <> ckey,
    StringQ[$FlexArmLastError] && StringContainsQ[$FlexArmLastError, ckey],
    "message was: " <> ToString[$FlexArmLastError]];
  check["invalid/" <> cname <> " reports key " <> ckey, ListQ[cval] && cval[[1]] === ckey,
    ToString[InputForm[cval]]],
  {i, Length[cases]}];

(* the failure is a real message, FlexArmScenario::invalid *)
expect[1];
check["FlexArmScenario::invalid is issued",
  Check[FlexArmScenario[{"plant" -> {"stiffness" -> -1}}]; "none", "issued"] === "issued",
  "no message"];

(* ---- valid scenarios: every spec/scenarios/json file loads and is its own resolution ---- *)
files = FileNames["*.json", FileNameJoin[{$specDir, "scenarios", "json"}]];
keys = Map[If[#[[1]] === "", #[[2]], #[[1]] <> "." <> #[[2]]] &, FlexArm`Private`$schema];
expect[1]; check["six spec scenarios", Length[files] == 6, files];
expect[Length[files] (1 + Length[keys])];
Do[
  vf = files[[i]]; vsc = FlexArmScenario[vf]; vraw = Import[vf, "JSON"];
  check["loads " <> FileNameTake[vf], ListQ[vsc], $FlexArmLastError];
  Do[
    vkey = keys[[j]]; va = getIn[vsc, vkey]; vb = getIn[vraw, vkey];
    check[FileNameTake[vf] <> " " <> vkey, va === vb || TrueQ[va == vb],
      ToString[InputForm[va]] <> " vs " <> ToString[InputForm[vb]]],
    {j, Length[keys]}],
  {i, Length[files]}];

(* ---- defaults equal the schema's ---- *)
schema = Import[FileNameJoin[{$specDir, "schema", "scenario.schema.json"}], "JSON"];
props = getIn[schema, "properties"];
def = FlexArmDefaultScenario[];
expect[Length[keys]];
Do[
  dsec = FlexArm`Private`$schema[[j, 1]]; dname = FlexArm`Private`$schema[[j, 2]];
  sd = If[dsec === "", getIn[getIn[props, dname], "default"],
    getIn[getIn[getIn[getIn[props, dsec], "properties"], dname], "default"]];
  pd = getIn[def, keys[[j]]];
  check["default " <> keys[[j]], sd === pd || TrueQ[sd == pd],
    ToString[InputForm[sd]] <> " vs " <> ToString[InputForm[pd]]],
  {j, Length[keys]}];
(* every schema key is known to the package, and no other *)
schemaKeys = {};
Do[
  If[getIn[props[[i, 2]], "type"] === "object",
    schemaKeys = Join[schemaKeys, Map[props[[i, 1]] <> "." <> # &, Map[First, getIn[props[[i, 2]], "properties"]]]],
    schemaKeys = Append[schemaKeys, props[[i, 1]]]],
  {i, Length[props]}];
expect[1];
check["package keys = schema keys", Sort[schemaKeys] === Sort[keys],
  ToString[Complement[schemaKeys, keys]] <> " / " <> ToString[Complement[keys, schemaKeys]]];

(* ---- integers accepted, booleans and strings not, phases empty allowed ---- *)
expect[32];
check["integer accepted for a number", ListQ[FlexArmScenario[{"plant" -> {"stiffness" -> 40}}]], $FlexArmLastError];
check["integer becomes a real", Head[getIn[FlexArmScenario[{"plant" -> {"stiffness" -> 40}}], "plant.stiffness"]] === Real, ""];
check["boolean rejected", Quiet[FlexArmScenario[{"plant" -> {"stiffness" -> True}}]] === $Failed &&
  StringContainsQ[$FlexArmLastError, "plant.stiffness"], $FlexArmLastError];
check["empty phases accepted", ListQ[FlexArmScenario[{"reference" -> {"phases" -> {}}}]], $FlexArmLastError];
check["no sines accepted", ListQ[FlexArmScenario[{"reference" -> {"amplitudes" -> {}, "frequencies" -> {}, "offset" -> 0.5}}]], $FlexArmLastError];
check["section must be an object", Quiet[FlexArmScenario[{"plant" -> 3}]] === $Failed &&
  StringContainsQ[$FlexArmLastError, "plant"], $FlexArmLastError];
check["name pattern", Quiet[FlexArmScenario[{"name" -> "a b"}]] === $Failed &&
  StringContainsQ[$FlexArmLastError, "name"], $FlexArmLastError];
check["description must be a string", Quiet[FlexArmScenario[{"description" -> 1}]] === $Failed &&
  StringContainsQ[$FlexArmLastError, "description"], $FlexArmLastError];
check["too many steps", Quiet[FlexArmScenario[{"sim" -> {"dt" -> 1.*^-4, "t_final" -> 1.*^4}}]] === $Failed &&
  StringContainsQ[$FlexArmLastError, "sim.t_final"], $FlexArmLastError];
check["J_hat at a bound is fine", ListQ[FlexArmScenario[{"initial" -> {"J_hat" -> 2.0}}]], $FlexArmLastError];
check["dt at the elastic limit accepted",
  ListQ[FlexArmScenario[{"plant" -> {"stiffness" -> 40.}, "sim" -> {"dt" -> 0.01, "t_final" -> 1.}}]], $FlexArmLastError];
check["missing file", Quiet[FlexArmScenario["/nonexistent/x.json"]] === $Failed, ""];

(* ---- overrides ---- *)
base = FlexArmDefaultScenario[];
s1 = FlexArmSet[base, "plant.stiffness", 10];
check["FlexArmSet number", ListQ[s1] && getIn[s1, "plant.stiffness"] == 10., s1];
check["FlexArmSet leaves other keys", ListQ[s1] && getIn[s1, "plant.link_inertia"] == 0.35, s1];
s2 = FlexArmSet[base, "adaptation.J_bounds", {0.1, 2}];
check["FlexArmSet list", ListQ[s2] && getIn[s2, "adaptation.J_bounds"] == {0.1, 2.}, s2];
s3 = FlexArmSet[base, {"sim.dt" -> 0.001, "sim.t_final" -> 0.5}];
check["FlexArmSet several keys", ListQ[s3] && getIn[s3, "sim.dt"] == 0.001 && getIn[s3, "sim.t_final"] == 0.5, s3];
check["FlexArmSet invalid value", Quiet[FlexArmSet[base, "plant.stiffness", -1]] === $Failed &&
  StringContainsQ[$FlexArmLastError, "plant.stiffness"], $FlexArmLastError];
check["FlexArmSet unknown key", Quiet[FlexArmSet[base, "plant.stifness", 1]] === $Failed &&
  StringContainsQ[$FlexArmLastError, "plant.stifness"], $FlexArmLastError];
check["FlexArmSet too deep", Quiet[FlexArmSet[base, "plant.stiffness.x", 1]] === $Failed &&
  StringContainsQ[$FlexArmLastError, "plant.stiffness.x"], $FlexArmLastError];
check["FlexArmSet non-finite", Quiet[FlexArmSet[base, "plant.stiffness", Infinity]] === $Failed &&
  StringContainsQ[$FlexArmLastError, "plant.stiffness"], $FlexArmLastError];
check["FlexArmSet NaN", Quiet[FlexArmSet[base, "initial.J_hat", Indeterminate]] === $Failed &&
  StringContainsQ[$FlexArmLastError, "initial.J_hat"], $FlexArmLastError];

(* ---- command-line values ---- *)
pv = FlexArmParseValue;
check["parse 10", pv["10"] === 10, pv["10"]];
check["parse 1e-3", pv["1e-3"] === 0.001, pv["1e-3"]];
check["parse -2.5E+2", pv["-2.5E+2"] === -250., pv["-2.5E+2"]];
check["parse 0.1 is the double 0.1", pv["0.1"] - 0.1 == 0, pv["0.1"]];
check["parse [0.1,2]", pv["[0.1,2]"] === {0.1, 2}, pv["[0.1,2]"]];
check["parse [ 0.1 , 2 ]", pv["[ 0.1 , 2 ]"] === {0.1, 2}, pv["[ 0.1 , 2 ]"]];
check["parse []", pv["[]"] === {}, pv["[]"]];
check["parse text", pv["forty"] === "forty", pv["forty"]];
check["parse inf", pv["inf"] === Infinity, pv["inf"]];
check["parse nan", pv["nan"] === Indeterminate, pv["nan"]];
check["parse true", pv["true"] === True, pv["true"]];

finish[];
