(* ::Package:: *)

(* FlexArm.wl -- Wolfram Language implementation of flexarm, the one-joint flexible-joint
   benchmark with an adaptive outer loop and a motor-side servo.

   The algorithm, stopping rules and outputs follow spec/SEMANTICS.md exactly; the keys, defaults,
   ranges and cross-field rules follow spec/schema/scenario.schema.json.

   The package runs unchanged in Mathematica and under Mathics3 (which CI uses).  To stay inside
   what Mathics3 implements, scenarios are plain nested rule lists (as Import[..., "JSON"] gives
   them), no associations, and no Clip / Lookup / KeyValueMap / AssociateTo. *)

BeginPackage["FlexArm`"];

FlexArmDefaultScenario::usage =
  "FlexArmDefaultScenario[] gives the fully resolved default scenario (the lesson's benchmark) as \
a nested rule list {\"name\" -> ..., \"plant\" -> {\"link_inertia\" -> ..., ...}, ...}.";

FlexArmScenario::usage =
  "FlexArmScenario[\"file.json\"] loads a scenario in the JSON form, overlays it over the \
defaults and validates every rule of the schema; on failure it issues FlexArmScenario::invalid \
naming the dotted key and the rule and returns $Failed.\n\
FlexArmScenario[overlay] does the same for a (partial) scenario given as a nested rule list.";

FlexArmValidate::usage =
  "FlexArmValidate[overlay] gives Null when the scenario (partial or resolved, as a nested rule \
list) is valid, else {key, rule} for the first broken rule, key being the dotted key.";

FlexArmSet::usage =
  "FlexArmSet[scenario, \"plant.stiffness\", 10] overrides one key (dotted path) and validates \
the result, returning the new scenario or $Failed.\n\
FlexArmSet[scenario, {key1 -> v1, key2 -> v2, ...}] applies several overrides, then validates \
once.";

FlexArmGet::usage =
  "FlexArmGet[scenario, \"plant.stiffness\"] gives the value at a dotted key (Missing[...] if \
absent).";

FlexArmReference::usage =
  "FlexArmReference[scenario, t] gives {q_d, q_d', q_d''} of the reference at time t.";

FlexArmProjection::usage =
  "FlexArmProjection[v, r, {lo, hi}] gives 0 if (v <= lo and r < 0) or (v >= hi and r > 0), \
else r.";

FlexArmClamp::usage = "FlexArmClamp[v, {lo, hi}] gives Min[Max[v, lo], hi].";

FlexArmDynamics::usage =
  "FlexArmDynamics[scenario, t, x] gives dx/dt of the closed loop for the state \
x = {q, q_dot, theta, theta_dot, J_hat, b_hat}.";

FlexArmRK4Step::usage =
  "FlexArmRK4Step[scenario, t, x] gives the state after one classical RK4 step of sim.dt from \
time t, with J_hat and b_hat clamped to their bounds.  FlexArmRK4Step[scenario, t, x, dt] uses \
the step dt.";

FlexArmSimulate::usage =
  "FlexArmSimulate[scenario] runs the canonical grid t_k = k dt (k = 0..N, N = round(t_final/dt)) \
with the stopping rules of SEMANTICS.md and gives {\"trace\" -> {\"t\" -> {...}, \"q\" -> ..., \
\"q_ref\" -> ..., \"theta\" -> ..., \"J_hat\" -> ..., \"b_hat\" -> ..., \"error\" -> ...}, \
\"summary\" -> {\"status\" -> ..., \"reason\" -> ..., \"stop_time\" -> ..., \"steps\" -> ..., \
\"rms_error\" -> ..., \"max_abs_error\" -> ..., \"J_hat_final\" -> ..., \"b_hat_final\" -> ..., \
\"q_final\" -> ..., \"q_dot_final\" -> ..., \"theta_final\" -> ..., \"theta_dot_final\" -> ...}}.";

FlexArmWriteTrace::usage =
  "FlexArmWriteTrace[file, result] writes the trace of FlexArmSimulate as CSV with the header \
t,q,q_ref,theta,J_hat,b_hat,error and numbers in %.17g (round-trip), atomically (temporary file \
in the same folder, then renamed).  Gives the file name.";

FlexArmWriteSummary::usage =
  "FlexArmWriteSummary[file, result] writes the summary of FlexArmSimulate as JSON, atomically. \
Gives the file name.";

FlexArmSummaryJSON::usage = "FlexArmSummaryJSON[result] gives the summary as a JSON string.";

FlexArmFormatNumber::usage =
  "FlexArmFormatNumber[x] formats a real number exactly as C's printf(\"%.17g\", x) does \
(round-trip).";

FlexArmElasticFrequency::usage =
  "FlexArmElasticFrequency[scenario] gives omega_e = Sqrt[K (1/J_m + 1/J_l)] in rad/s, the \
frequency of the elastic (anti-phase) mode of the free two-inertia system.";

FlexArmParseValue::usage =
  "FlexArmParseValue[\"text\"] parses a command-line override value as the TOML value of v = text: \
a number (also inf and nan), a string, a list such as [0.1,2], true/false, an inline table, a date; \
or else the plain string.";

FlexArmScenarioFromJSON::usage =
  "FlexArmScenarioFromJSON[file] imports a JSON scenario file as a rule list (not yet validated); \
$Failed if it cannot be read.";

FlexArmSetRule::usage =
  "FlexArmSetRule[\"KEY=VALUE\"] reads one command-line override (spec/CLI.md): {key, value} with \
the value read as a TOML value, or $Failed with the reason in $FlexArmLastError.";

FlexArmScenarioJSON::usage =
  "FlexArmScenarioJSON[scenario] gives the resolved scenario as JSON text.";

FlexArmScenarioFileJSON::usage =
  "FlexArmScenarioFileJSON[scenario] gives the resolved scenario as JSON text in ASCII (a run \
folder's scenario.json): every character outside printable ASCII as a \\u escape.";

FlexArmScenarioTOML::usage =
  "FlexArmScenarioTOML[scenario] gives the resolved scenario as TOML text in ASCII (a run folder's \
scenario.toml): the top-level keys, then one table per section; it reads back as the same scenario.";

FlexArmQuotedString::usage =
  "FlexArmQuotedString[s] gives s as a string literal that JSON and TOML both read as s, in ASCII: \
quote, backslash and every character outside printable ASCII escaped (\\uXXXX; above U+FFFF a \
surrogate pair, or \\UXXXXXXXX with toml -> True).";

$FlexArmVersion::usage = "$FlexArmVersion is flexarm's version (the project's).";

FlexArmSignals::usage =
  "FlexArmSignals[scenario, t, x] gives {filtered_error, elastic_torque, desired_torque, \
motor_torque} at time t and state x.";

$FlexArmLastError::usage =
  "$FlexArmLastError is the text \"key: rule\" of the last validation failure (\"\" if none).";

FlexArmScenario::invalid = "`1`: `2`";
FlexArmScenario::file = "cannot read scenario file `1`: `2`";
FlexArmSimulate::cut = "the run was cut short: `1` samples recorded, `2` expected";

Begin["`Private`"];

$FlexArmLastError = "";

(* ------------------------------------------------------------------------------------------ *)
(* Schema: {section, key, type, default, constraint}.  section "" is the top level.            *)
(* types: "string", "number", "pair" (2 numbers), "state" (4 numbers), "list" (any length).     *)
(* constraints: "pos" (> 0), "nonneg" (>= 0), "entriesNonneg", "name", None.                    *)
(* ------------------------------------------------------------------------------------------ *)

$sections = {"plant", "controller", "adaptation", "initial", "reference", "sim", "limits"};

$schema = {
  {"", "name", "string", "benchmark", "name"},
  {"", "description", "string", "", None},
  {"plant", "link_inertia", "number", 0.35, "pos"},
  {"plant", "link_damping", "number", 0.08, "nonneg"},
  {"plant", "motor_inertia", "number", 0.05, "pos"},
  {"plant", "motor_damping", "number", 0.03, "nonneg"},
  {"plant", "stiffness", "number", 40.0, "pos"},
  {"controller", "lambda", "number", 3.0, "pos"},
  {"controller", "k_s", "number", 5.0, "pos"},
  {"controller", "k_pm", "number", 120.0, "pos"},
  {"controller", "k_dm", "number", 4.0, "nonneg"},
  {"adaptation", "gamma_J", "number", 0.40, "nonneg"},
  {"adaptation", "gamma_b", "number", 0.15, "nonneg"},
  {"adaptation", "J_bounds", "pair", {0.05, 2.0}, None},
  {"adaptation", "b_bounds", "pair", {0.0, 2.0}, None},
  {"initial", "J_hat", "number", 0.18, None},
  {"initial", "b_hat", "number", 0.02, None},
  {"initial", "state", "state", {0.0, 0.0, 0.0, 0.0}, None},
  {"reference", "amplitudes", "list", {0.5, 0.2}, None},
  {"reference", "frequencies", "list", {1.2, 0.4}, "entriesNonneg"},
  {"reference", "phases", "list", {}, None},
  {"reference", "offset", "number", 0.0, None},
  {"sim", "dt", "number", 5.0*^-4, "pos"},
  {"sim", "t_final", "number", 12.0, "pos"},
  {"limits", "max_deflection", "number", 0.0, "nonneg"}
};

$maxSteps = 50000000;
$maxSamples = 10000001;   (* spec/CLI.md: the trace is kept in memory, N + 1 samples at most *)

(* ---- small helpers on rule lists (no associations: Mathics3 handles them only in part) ---- *)

(* predicates by pattern: Mathics3 dispatches on a pattern about ten times faster than it
   evaluates the same test written with && and || *)
ruleListQ[{(_String -> _) ...}] := True;
ruleListQ[_] := False;
objectQ[{(_String -> _) ...}] := True;
objectQ[_] := False;

keyOf[Rule[k_, _]] := k;
keyOf[_] := Null;

(* Cases and Position on the rules themselves: several times faster under Mathics3 than a Map of
   keyOf first (validating a scenario makes a few hundred lookups) *)
getKey[rules_List, key_String] :=
  Module[{hits = Cases[rules, HoldPattern[key -> v_] :> v, {1}]},
    If[hits === {}, Missing["KeyAbsent", key], First[hits]]];
getKey[_, key_String] := Missing["KeyAbsent", key];

hasKey[rules_List, key_String] := MemberQ[rules, HoldPattern[key -> _]];
hasKey[_, _] := False;

setKey[rules_List, key_String, value_] :=
  Module[{pos = Position[rules, HoldPattern[key -> _], {1}]},
    If[pos === {}, Append[rules, Rule[key, value]],
      (* no Part assignment here: Mathics3 10 crashes assigning a Rule into a list of rules *)
      Join[Take[rules, pos[[1, 1]] - 1], {Rule[key, value]}, Drop[rules, pos[[1, 1]]]]]];

dotted[sec_String, key_String] := If[sec === "", key, sec <> "." <> key];

splitKey[key_String] := StringSplit[key, "."];

FlexArmGet[sc_, key_String] := getPath[sc, splitKey[key], key];
getPath[v_, {}, _] := v;
getPath[v_List, {p_, rest___}, key_] := getPath[getKey[v, p], {rest}, key];
getPath[_, {_, ___}, key_] := Missing["KeyAbsent", key];

(* ---- defaults, overlay, resolution ---- *)

(* computed once: every validation starts from it *)
$defaultScenario =
  Join[
    Map[Rule[#[[2]], #[[4]]] &, Select[$schema, #[[1]] === "" &]],
    Map[Function[sec, Rule[sec, Map[Rule[#[[2]], #[[4]]] &, Select[$schema, #[[1]] === sec &]]]],
      $sections]];
FlexArmDefaultScenario[] := $defaultScenario;

numberQ[_Integer] := True;
numberQ[_Real] := True;
numberQ[_] := False;
nonFiniteQ[x_Real] := !(Abs[x] <= $MaxMachineNumber);
nonFiniteQ[_DirectedInfinity | Indeterminate | ComplexInfinity | Overflow[] | Underflow[]] := True;
nonFiniteQ[_] := False;
finiteQ[x_Integer] := Abs[x] <= $MaxMachineNumber;
finiteQ[x_Real] := Abs[x] <= $MaxMachineNumber;
finiteQ[_] := False;

(* ---- the core-v2 profile ---- *)
(* Keys marked "x-profile": "core" (on the key or on its whole section) in
   spec/schema/scenario.schema.json are options that only the C++ core and the Python package run.
   This package runs the one-joint profile: it accepts such a key only when it holds exactly its
   schema default.  The list {{section, key, default}, ...} is CoreKeys.wl beside the package,
   written from the schema by make_core_keys.py (reading the schema itself at every start cost
   about 4 s under Mathics3); without that file no core key is known, and each is an unknown key. *)

$packageDir = DirectoryName[$InputFileName];

$profileRule = "supported by the C++ and Python implementations only (this one runs the one-joint profile)";

$coreKeys = With[{file = FileNameJoin[{$packageDir, "CoreKeys.wl"}]},
  With[{keys = If[FileExistsQ[file], Quiet[Get[file]], {}]},
    If[MatchQ[keys, {{_String, _String, _} ...}], keys, {}]]];

(* sections that hold core keys only (actuator, disturbance, sensing) *)
$coreSections = Complement[Union[Map[First, $coreKeys]], Append[$sections, ""]];

(* the default of a core key, Missing["NotCore"] for any other: one definition per core key *)
Scan[With[{sec = #[[1]], key = #[[2]], d = #[[3]]}, coreDefault[sec, key] = d] &, Reverse[$coreKeys]];
coreDefault[_String, _String] := Missing["NotCore"];

(* "exactly its default": the same string, or a number of the same value (an integer 0 for 0.0) *)
atDefaultQ[v_, d_String] := v === d;
atDefaultQ[v_, d_?numberQ] := finiteQ[v] && v == d;
atDefaultQ[v_List, d_List] := Length[v] == Length[d] && allTrue[Transpose[{v, d}], atDefaultQ[#[[1]], #[[2]]] &];
atDefaultQ[v_, d_] := v === d;

(* Null when a core key holds its default, else {key, rule} *)
checkCore[sec_String, key_String, v_] :=
  Module[{d = coreDefault[sec, key]},
    Which[
      MatchQ[d, _Missing], {dotted[sec, key], "unknown key"},
      atDefaultQ[v, d], Null,
      True, {dotted[sec, key], $profileRule}]];

(* overlay a partial scenario over the defaults; gives {scenario, problem} where problem is Null
   or {key, rule}.  Unknown keys, wrongly shaped sections and core keys away from their defaults
   are found here; core keys at their defaults are accepted and dropped. *)
overlay[partial_] :=
  Catch[
    Module[{out = FlexArmDefaultScenario[]},
      If[!objectQ[partial], Throw[{out, {"(scenario)", "must be a JSON object"}}, "flexarm"]];
      Scan[
        Function[r,
          Module[{k = r[[1]], v = r[[2]], p},
            Which[
              MemberQ[{"name", "description"}, k], out = setKey[out, k, v],
              MemberQ[$sections, k],
                If[!objectQ[v], Throw[{out, {k, "must be an object (a table of keys)"}}, "flexarm"]];
                Module[{sec = getKey[out, k]},
                  Scan[
                    Function[r2,
                      If[hasKey[sec, r2[[1]]],
                        sec = setKey[sec, r2[[1]], r2[[2]]],
                        p = checkCore[k, r2[[1]], r2[[2]]];
                        If[p =!= Null, Throw[{out, p}, "flexarm"]]]],
                    v];
                  out = setKey[out, k, sec]],
              MemberQ[$coreSections, k],
                If[!objectQ[v], Throw[{out, {k, "must be an object (a table of keys)"}}, "flexarm"]];
                Scan[
                  Function[r2,
                    p = checkCore[k, r2[[1]], r2[[2]]];
                    If[p =!= Null, Throw[{out, p}, "flexarm"]]],
                  v],
              !MatchQ[coreDefault["", k], _Missing],
                p = checkCore["", k, v];
                If[p =!= Null, Throw[{out, p}, "flexarm"]],
              True, Throw[{out, {k, "unknown key"}}, "flexarm"]]]],
        partial];
      {out, Null}],
    "flexarm"];

(* per-key type and range checks; gives Null or {key, rule}.  The first definitions pass the
   common valid numbers and strings at once (under Mathics3 a pattern is much cheaper than the
   general checks below, which give Null for these too) *)
checkEntry[{_, _, "number", _, None}, v_Real] /; Abs[v] <= $MaxMachineNumber := Null;
checkEntry[{_, _, "number", _, "pos"}, v_Real] /; 0 < v <= $MaxMachineNumber := Null;
checkEntry[{_, _, "number", _, "nonneg"}, v_Real] /; 0 <= v <= $MaxMachineNumber := Null;
checkEntry[{_, _, "string", _, None}, _String] := Null;
checkEntry[{sec_, key_, type_, default_, constraint_}, value_] :=
  Module[{dk = dotted[sec, key]},
    Catch[
      Switch[type,
        "string",
          If[!StringQ[value], Throw[{dk, "must be a string"}, "e"]];
          If[constraint === "name" && !StringMatchQ[value, RegularExpression["[A-Za-z0-9_][A-Za-z0-9_.-]*"]],
            Throw[{dk, "must start with a letter, digit or _ and contain only letters, digits, _ . - (^[A-Za-z0-9_][A-Za-z0-9_.-]*$)"}, "e"]],
        "number",
          If[nonFiniteQ[value], Throw[{dk, "must be a finite number"}, "e"]];
          If[!numberQ[value], Throw[{dk, "must be a number" <>
            If[StringQ[value], " (got '" <> value <> "')", ""]}, "e"]];
          If[hugeQ[value], Throw[{dk, $hugeRule}, "e"]];
          If[constraint === "pos" && !(value > 0), Throw[{dk, "must be > 0"}, "e"]];
          If[constraint === "nonneg" && !(value >= 0), Throw[{dk, "must be >= 0"}, "e"]],
        "pair" | "state" | "list",
          If[!ListQ[value], Throw[{dk, "must be a list of numbers"}, "e"]];
          If[anyTrue[value, nonFiniteQ], Throw[{dk, "entries must be finite numbers"}, "e"]];
          If[!allTrue[value, numberQ], Throw[{dk, "must be a list of numbers"}, "e"]];
          If[anyTrue[value, hugeQ], Throw[{dk, "entries: " <> $hugeRule}, "e"]];
          If[type === "pair" && Length[value] =!= 2, Throw[{dk, "must have 2 entries [min, max]"}, "e"]];
          If[type === "state" && Length[value] =!= 4,
            Throw[{dk, "must have 4 entries [q, q_dot, theta, theta_dot]"}, "e"]];
          If[constraint === "entriesNonneg" && !allTrue[value, # >= 0 &],
            Throw[{dk, "entries must be >= 0"}, "e"]]
      ];
      Null,
      "e"]];

(* an integer literal beyond 2^53 does not convert to a double exactly (spec/CLI.md) *)
hugeQ[x_] := Head[x] === Integer && Abs[x] > 9007199254740992;
$hugeRule = "must be an integer of magnitude at most 2^53";

anyTrue[l_List, f_] := Or @@ Map[f, l];
allTrue[l_List, f_] := And @@ Map[f, l];

(* cross-field rules (x-rules), on a scenario whose entries passed checkEntry *)
(* VALS: the values of SC in the order of $schema (schemaValues) *)
checkRules[sc_] := checkRules[sc, schemaValues[sc]];
checkRules[sc_, vals_List] :=
  Catch[
    Module[{jb = vals[[schemaAt["adaptation.J_bounds"]]], bb = vals[[schemaAt["adaptation.b_bounds"]]],
            jh = vals[[schemaAt["initial.J_hat"]]], bh = vals[[schemaAt["initial.b_hat"]]],
            amp = vals[[schemaAt["reference.amplitudes"]]], fr = vals[[schemaAt["reference.frequencies"]]],
            ph = vals[[schemaAt["reference.phases"]]], dt = vals[[schemaAt["sim.dt"]]],
            tf = vals[[schemaAt["sim.t_final"]]], md = vals[[schemaAt["limits.max_deflection"]]],
            st = vals[[schemaAt["initial.state"]]], n, we},
      If[!(jb[[1]] > 0), Throw[{"adaptation.J_bounds", "min must be > 0"}, "r"]];
      If[!(jb[[1]] <= jb[[2]]), Throw[{"adaptation.J_bounds", "min must be <= max"}, "r"]];
      If[!(bb[[1]] >= 0), Throw[{"adaptation.b_bounds", "min must be >= 0"}, "r"]];
      If[!(bb[[1]] <= bb[[2]]), Throw[{"adaptation.b_bounds", "min must be <= max"}, "r"]];
      If[!(jb[[1]] <= jh <= jb[[2]]),
        Throw[{"initial.J_hat", "must lie in adaptation.J_bounds [" <> fmt[jb[[1]]] <> ", " <>
          fmt[jb[[2]]] <> "]"}, "r"]];
      If[!(bb[[1]] <= bh <= bb[[2]]),
        Throw[{"initial.b_hat", "must lie in adaptation.b_bounds [" <> fmt[bb[[1]]] <> ", " <>
          fmt[bb[[2]]] <> "]"}, "r"]];
      If[Length[fr] =!= Length[amp],
        Throw[{"reference.frequencies", "must have the same length as amplitudes (" <>
          ToString[Length[amp]] <> ")"}, "r"]];
      If[Length[ph] =!= 0 && Length[ph] =!= Length[amp],
        Throw[{"reference.phases", "must be empty or have the same length as amplitudes (" <>
          ToString[Length[amp]] <> ")"}, "r"]];
      n = Round[tf/dt];
      If[!(Abs[n dt - tf] <= 1.*^-9 tf),
        Throw[{"sim.t_final", "t_final/dt must be an integer (within a relative 1e-9)"}, "r"]];
      If[!(1 <= n <= $maxSteps),
        Throw[{"sim.t_final", "t_final/dt must be between 1 and " <> ToString[$maxSteps] <>
          " steps (got " <> ToString[n] <> ")"}, "r"]];
      If[n + 1 > $maxSamples,
        Throw[{"sim.t_final", "the trace would hold " <> ToString[n + 1] <> " samples (" <>
          ToString[Length[$traceColumns]] <> " columns, " <>
          ToString[Round[8 Length[$traceColumns] (n + 1)/10^6]] <> " MB at 8 bytes a number), more than " <>
          ToString[$maxSamples]}, "r"]];
      we = FlexArmElasticFrequency[sc];
      If[!(dt <= 2. Pi/(20. we)),
        Throw[{"sim.dt", "must resolve the elastic mode: dt <= 2 pi/(20 omega_e) = " <>
          fmt[N[2 Pi/(20 we)]] <> " s (omega_e = " <> fmt[we] <> " rad/s)"}, "r"]];
      If[md > 0 && Abs[st[[3]] - st[[1]]] > md,
        Throw[{"limits.max_deflection", "exceeded by initial.state (|theta - q| = " <>
          fmt[N[Abs[st[[3]] - st[[1]]]]] <> ")"}, "r"]];
      Null],
    "r"];

fmt[x_] := FlexArmFormatNumber[N[x]];

(* the values of a resolved scenario in the order of $schema: read off its entries when they are in
   that order (an overlay of the defaults keeps it), else looked up one by one *)
$schemaPaths = Map[{#[[1]], #[[2]]} &, $schema];
(* schemaAt["sim.dt"]: the position of a dotted key in $schema *)
Do[schemaAt[dotted[$schema[[i, 1]], $schema[[i, 2]]]] = i, {i, Length[$schema]}];
schemaValues[sc_List] :=
  Module[{entries = Quiet[Join[
      Map[{"", #[[1]], #[[2]]} &, Take[sc, Min[2, Length[sc]]]],
      Flatten[Map[Function[r, Map[{r[[1]], #[[1]], #[[2]]} &, r[[2]]]], Drop[sc, Min[2, Length[sc]]]], 1]]]},
    If[ListQ[entries] && Length[entries] === Length[$schemaPaths] && entries[[All, {1, 2}]] === $schemaPaths,
      entries[[All, 3]],
      Map[FlexArmGet[sc, dotted[#[[1]], #[[2]]]] &, $schema]]];

(* full validation of a partial scenario; gives {resolved, problem} *)
validate[partial_] :=
  Module[{ov = overlay[partial], sc, prob = Null, vals},
    sc = ov[[1]];
    If[ov[[2]] =!= Null, Return[{sc, ov[[2]]}]];
    prob = Catch[
      vals = schemaValues[sc];
      MapThread[If[# =!= Null, Throw[#, "entry"]] &[checkEntry[#1, #2]] &, {$schema, vals}];
      Null,
      "entry"];
    If[prob === Null, prob = checkRules[sc, vals]];
    {If[prob === Null, normalize[sc], sc], prob}];

(* integers become reals, so that the arithmetic is machine arithmetic everywhere *)
normalize[sc_] :=
  Map[
    Function[r,
      If[MemberQ[$sections, r[[1]]],
        Rule[r[[1]], Map[Function[r2, Rule[r2[[1]], toReal[r2[[2]]]]], r[[2]]]],
        r]],
    sc];
toReal[x_?numberQ] := N[x];
toReal[x_List] := Map[toReal, x];
toReal[x_] := x;

FlexArmValidate[partial_] := Block[{$IterationLimit = Infinity}, validate[partial][[2]]];

fail[{key_, rule_}] := (
  $FlexArmLastError = key <> ": " <> rule;
  Message[FlexArmScenario::invalid, key, rule];
  $Failed);

FlexArmScenario[partial_List] :=
  Block[{$IterationLimit = Infinity}, Module[{v = validate[partial]},
    If[v[[2]] === Null, $FlexArmLastError = ""; v[[1]], fail[v[[2]]]]]];

FlexArmScenarioFromJSON[file_String] :=
  Module[{r},
    If[!FileExistsQ[file], Message[FlexArmScenario::file, file, "no such file"];
      $FlexArmLastError = file <> ": no such file"; Return[$Failed]];
    r = Quiet[Import[file, "JSON"]];
    If[!ListQ[r], Message[FlexArmScenario::file, file, "not valid JSON"];
      $FlexArmLastError = file <> ": not valid JSON"; Return[$Failed]];
    r];

FlexArmScenario[file_String] :=
  Module[{r = FlexArmScenarioFromJSON[file]},
    If[r === $Failed, $Failed, FlexArmScenario[r]]];

(* overrides: work on the raw (partial or resolved) rule list, then validate *)
setRaw[sc_List, key_String, value_] :=
  Module[{parts = splitKey[key]},
    Which[
      Length[parts] == 1, setKey[sc, parts[[1]], value],
      Length[parts] == 2,
        setKey[sc, parts[[1]],
          setKey[With[{s = getKey[sc, parts[[1]]]}, If[objectQ[s], s, {}]], parts[[2]], value]],
      True, Throw[{key, "unknown key"}, "flexarmset"]]];

FlexArmSet[sc_List, key_String, value_] := FlexArmSet[sc, {key -> value}];
FlexArmSet[sc_List, rules : {(_String -> _) ...}] :=
  Module[{r},
    r = Catch[Fold[setRaw[#1, #2[[1]], #2[[2]]] &, sc, rules], "flexarmset"];
    If[MatchQ[r, {_String, _String}] && !objectQ[r], fail[r], FlexArmScenario[r]]];
FlexArmSet[$Failed, ___] := $Failed;

(* command-line values (spec/CLI.md, "--set"): VALUE is read as the value of the TOML document
   v = VALUE -- an integer or float (also inf, nan, 1_000, 0x1f), a boolean, a basic, literal or
   multi-line string, an array (over several lines, with comments), an inline table (given back as
   tomlInlineTable[key -> value, ...]), a date or time (tomlDate[literal], which no key takes),
   followed by blanks and comments only -- and anything that is not one is the bare string itself. *)
$tomlFloat = RegularExpression[
  "[+-]?(0|[1-9](_?[0-9])*)((\\.[0-9](_?[0-9])*)([eE][+-]?[0-9](_?[0-9])*)?|[eE][+-]?[0-9](_?[0-9])*)"];
$tomlInt = RegularExpression["[+-]?(0|[1-9](_?[0-9])*)"];
$tomlHex = RegularExpression["0x[0-9A-Fa-f](_?[0-9A-Fa-f])*"];
$tomlOct = RegularExpression["0o[0-7](_?[0-7])*"];
$tomlBin = RegularExpression["0b[01](_?[01])*"];

FlexArmParseValue[text_String] :=
  Module[{s = blankTrim[text], r},
    r = Catch[Catch[tomlValue[s], "tomlValueDone"], "toml"];
    (* after the value only blanks, line breaks and comments: the document v = VALUE holds v only *)
    If[ListQ[r] && Length[r] == 2 && StringMatchQ[r[[2]], RegularExpression["(?:[ \\t\\r\\n]|#[^\\n]*)*"]],
      r[[1]], s]];

(* what --set ignores around KEY and VALUE: spaces, tabs and line breaks, nothing else *)
blankTrim[s_String] := StringReplace[s, RegularExpression["^[ \\t\\r\\n]+|[ \\t\\r\\n]+$"] -> ""];

(* the most brackets and braces open at once in a TOML value, outside strings and comments
   (unbalanced ones count too); counted one by one only when 64 could be open at all *)
$tomlNoise = RegularExpression[
  "\"\"\"[\\s\\S]*?\"\"\"|'''[\\s\\S]*?'''|\"(?:[^\"\\\\\\n]|\\\\.)*\"|'[^'\\n]*'|#[^\\n]*|[^\\[\\]{}\"'#]+"];
valueDepth[s_String] :=
  Module[{t = StringReplace[s, $tomlNoise -> ""], opens, d = 0, deepest = 0},
    opens = Length[StringPosition[t, RegularExpression["[\\[{]"]]];
    If[opens < 64, opens,
      Do[Which[c == 91 || c == 123, d = d + 1; If[d > deepest, deepest = d], c == 93 || c == 125, d = Max[0, d - 1]],
        {c, ToCharacterCode[t]}];
      deepest]];

tomlFail[] := Throw[$Failed, "toml"];

(* blanks; and blanks, line breaks and comments (inside an array) *)
tomlSkip[s_String] := StringReplace[s, RegularExpression["^[ \\t]+"] -> ""];
tomlSkipAll[s_String] := StringReplace[s, RegularExpression["^(?:[ \\t\\r\\n]|#[^\\n]*)+"] -> ""];
firstChar[s_String] := If[s === "", "", StringTake[s, 1]];

(* {value, rest of the text} for the TOML value at the start of s, thrown to "tomlValueDone".
   Arrays and inline tables are parsed with a stack of their own, not by recursion: Mathics3 stops
   a recursion at about 28 levels. *)
tomlValue[s0_String] :=
  Module[{s = tomlSkip[s0], stack = {}, v, got, c, r, frame},
    While[True,
      s = If[stack =!= {} && stack[[-1, 1]] === "a", tomlSkipAll[s], tomlSkip[s]];
      c = firstChar[s];
      got = False;
      Which[
        c === "[",
          s = tomlSkipAll[StringDrop[s, 1]];
          If[firstChar[s] === "]", v = {}; s = StringDrop[s, 1]; got = True,
            stack = Append[stack, {"a", {}, Null}]],
        c === "{",
          s = tomlSkip[StringDrop[s, 1]];
          If[firstChar[s] === "}", v = tomlInlineTable[]; s = StringDrop[s, 1]; got = True,
            r = tomlKey[s]; stack = Append[stack, {"t", {}, r[[1]]}]; s = r[[2]]],
        True,
          r = tomlScalarValue[s]; v = r[[1]]; s = r[[2]]; got = True];
      (* a whole value: into its container, closing each container it completes *)
      While[got,
        If[stack === {}, Throw[{v, s}, "tomlValueDone"]];
        frame = stack[[-1]];
        If[frame[[1]] === "a",
          frame = {"a", Append[frame[[2]], v], Null};
          s = tomlSkipAll[s];
          Which[
            firstChar[s] === ",",
              s = tomlSkipAll[StringDrop[s, 1]];
              If[firstChar[s] === "]", s = StringDrop[s, 1]; v = frame[[2]]; stack = Most[stack],
                stack = Append[Most[stack], frame]; got = False],
            firstChar[s] === "]", s = StringDrop[s, 1]; v = frame[[2]]; stack = Most[stack],
            True, tomlFail[]],
          If[MemberQ[Map[First, frame[[2]]], frame[[3]]], tomlFail[]];   (* a key given twice *)
          frame = {"t", Append[frame[[2]], frame[[3]] -> v], Null};
          s = tomlSkip[s];
          Which[
            firstChar[s] === ",",
              r = tomlKey[tomlSkip[StringDrop[s, 1]]];
              stack = Append[Most[stack], {"t", frame[[2]], r[[1]]}]; s = r[[2]]; got = False,
            firstChar[s] === "}", s = StringDrop[s, 1]; v = tomlInlineTable @@ frame[[2]]; stack = Most[stack],
            True, tomlFail[]]]]]];

(* a key of an inline table and its '=': {key, the text after the '=' and the blanks}; a dotted
   key a.b is one key here, its parts joined *)
tomlKey[s0_String] :=
  Module[{s = s0, parts = {}, r, pos, more = True},
    While[more,
      Which[
        firstChar[s] === "\"", r = tomlBasic[StringDrop[s, 1]]; parts = Append[parts, r[[1]]]; s = r[[2]],
        firstChar[s] === "'",
          pos = StringPosition[StringDrop[s, 1], "'"];
          If[pos === {}, tomlFail[]];
          parts = Append[parts, StringTake[s, {2, pos[[1, 1]]}]]; s = StringDrop[s, pos[[1, 1]] + 1],
        True,
          pos = StringPosition[s, RegularExpression["[^A-Za-z0-9_-]"]];
          r = If[pos === {}, s, StringTake[s, pos[[1, 1]] - 1]];
          If[r === "", tomlFail[]];
          parts = Append[parts, r]; s = StringDrop[s, StringLength[r]]];
      s = tomlSkip[s];
      If[firstChar[s] === ".", s = tomlSkip[StringDrop[s, 1]], more = False]];
    If[firstChar[s] =!= "=", tomlFail[]];
    {StringRiffle[parts, "."], tomlSkip[StringDrop[s, 1]]}];

(* a string, a date or time, or a bare token (a number, a boolean) at the start of s: {value, rest} *)
tomlScalarValue[s_String] :=
  Module[{c = firstChar[s], three = StringTake[s, Min[3, StringLength[s]]], pos, tok, m},
    Which[
      three === "\"\"\"" || three === "'''", tomlMultiline[s],
      c === "\"", tomlBasic[StringDrop[s, 1]],
      c === "'",
        pos = StringPosition[StringDrop[s, 1], "'"];
        If[pos === {} || StringContainsQ[StringTake[s, {2, pos[[1, 1]]}], "\n"], tomlFail[]];
        {StringTake[s, {2, pos[[1, 1]]}], StringDrop[s, pos[[1, 1]] + 1]},
      (m = tomlDateTime[s]) =!= None, m,
      True,
        (* a bare token runs to whitespace, a comma, a closing bracket or a comment *)
        pos = StringPosition[s, RegularExpression["[\\s,\\]}#]"]];
        tok = If[pos === {}, s, StringTake[s, pos[[1, 1]] - 1]];
        {tomlScalar[tok], StringDrop[s, StringLength[tok]]}]];

(* a TOML 1.0 date, time or date-time at the start of s: {tomlDate[literal], rest}, which no
   scenario key takes; None when none starts there; one out of range (1979-13-45) is no TOML value *)
$tomlDateForms = {
  {"date-time", "([0-9]{4})-([0-9]{2})-([0-9]{2})[Tt ]([0-9]{2}):([0-9]{2}):([0-9]{2})(?:\\.[0-9]+)?(?:[Zz]|[+-]([0-9]{2}):([0-9]{2}))?"},
  {"date", "([0-9]{4})-([0-9]{2})-([0-9]{2})"},
  {"time", "([0-9]{2}):([0-9]{2}):([0-9]{2})(?:\\.[0-9]+)?"}};
tomlDateTime[s_String] :=
  Module[{hit = None, form, lit, n, y, days},
    Scan[
      Function[f, If[hit === None,
        With[{c = StringCases[s, RegularExpression["^" <> f[[2]] <> "(?=[ \\t\\r\\n,\\]}#]|$)"], 1]},
          If[c =!= {}, hit = {f[[1]], c[[1]]}]]]],
      $tomlDateForms];
    If[hit === None, None,
      {form, lit} = hit;
      (* year, month, day, hour, minute, second, offset hours and minutes *)
      n = ToExpression /@ StringCases[StringReplace[lit, RegularExpression["\\.[0-9]+"] -> ""], RegularExpression["[0-9]+"]];
      n = Which[form === "time", Join[{2000, 1, 1}, n], form === "date", Join[n, {0, 0, 0}], True, n];
      n = PadRight[n, 8];
      y = n[[1]];
      days = {31, If[Mod[y, 4] == 0 && (Mod[y, 100] != 0 || Mod[y, 400] == 0), 29, 28], 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
      If[n[[2]] < 1 || n[[2]] > 12 || n[[3]] < 1 || n[[3]] > days[[n[[2]]]] || n[[4]] > 23 || n[[5]] > 59 ||
         n[[6]] > 59 || n[[7]] > 23 || n[[8]] > 59, tomlFail[]];
      {tomlDate[lit], StringDrop[s, StringLength[lit]]}]];

(* a multi-line string at the start of s ("""...""" or '''...'''): {text, rest}. A line break right
   after the opening quotes is dropped; in """ strings the escapes of basic strings apply, and a
   backslash at the end of a line drops the break and the blanks after it. *)
tomlMultiline[s_String] :=
  Module[{q = StringTake[s, 1], body = StringDrop[s, 3], pos, raw, k},
    pos = StringPosition[body, q <> q <> q];
    (* in a """ string, the first """ that no backslash escapes *)
    If[q === "\"", pos = Select[pos, EvenQ[backslashesBefore[body, #[[1]]]] &]];
    If[pos === {}, tomlFail[]];
    k = pos[[1, 1]];
    raw = StringReplace[StringTake[body, k - 1], RegularExpression["^\\r?\\n"] -> ""];
    If[q === "\"",
      raw = tomlEscapes[StringReplace[raw, RegularExpression["\\\\[ \\t]*\\r?\\n[ \\t\\r\\n]*"] -> ""]]];
    {raw, StringDrop[body, k + 2]}];

backslashesBefore[s_String, k_Integer] :=
  StringLength[StringReplace[StringTake[s, k - 1], RegularExpression["^[\\s\\S]*?(\\\\*)$"] -> "$1"]];

(* a "basic" string after its opening quote: {text, rest} *)
tomlBasic[s_String] := Catch[
  Module[{i = 1, n = StringLength[s], out = "", c, r},
    While[True,
      If[i > n, tomlFail[]];
      c = StringTake[s, {i}];
      Which[
        c === "\"", Throw[{out, StringDrop[s, i]}, "tomlDone"],
        c === "\\", r = tomlEscape[s, i]; out = out <> r[[1]]; i = r[[2]],
        True, out = out <> c; i = i + 1]]], "tomlDone"];

(* every escape of s decoded (the body of a multi-line basic string) *)
tomlEscapes[s_String] :=
  Module[{i = 1, n = StringLength[s], out = "", c, r},
    While[i <= n,
      c = StringTake[s, {i}];
      If[c === "\\", r = tomlEscape[s, i]; out = out <> r[[1]]; i = r[[2]], out = out <> c; i = i + 1]];
    out];

(* the escape at s[[i]] (a backslash): {its text, the position after it} *)
tomlEscape[s_String, i_Integer] :=
  Module[{n = StringLength[s], e, h},
    If[i + 1 > n, tomlFail[]];
    e = StringTake[s, {i + 1}];
    Which[
      e === "\"" || e === "\\", {e, i + 2},
      e === "n", {"\n", i + 2},
      e === "t", {"\t", i + 2},
      e === "r", {"\r", i + 2},
      e === "b" || e === "f", {FromCharacterCode[If[e === "b", 8, 12]], i + 2},
      e === "u" || e === "U",
        h = If[e === "u", 4, 8];
        If[i + 1 + h > n || !StringMatchQ[StringTake[s, {i + 2, i + 1 + h}], RegularExpression["[0-9A-Fa-f]+"]],
          tomlFail[]];
        (* a Unicode scalar value only: no surrogate, nothing beyond U+10FFFF *)
        With[{cp = FromDigits[StringTake[s, {i + 2, i + 1 + h}], 16]},
          If[(55296 <= cp <= 57343) || cp > 1114111, tomlFail[]];
          {FromCharacterCode[cp], i + 2 + h}],
      True, tomlFail[]]];

tomlScalar[tok_String] :=
  Which[
    tok === "true", True,
    tok === "false", False,
    MemberQ[{"inf", "+inf"}, tok], Infinity,
    tok === "-inf", -Infinity,
    MemberQ[{"nan", "+nan", "-nan"}, tok], Indeterminate,
    StringMatchQ[tok, $tomlFloat], parseNumber[StringReplace[tok, "_" -> ""]],
    StringMatchQ[tok, $tomlInt], ToExpression[StringReplace[StringReplace[tok, "_" -> ""], StartOfString ~~ "+" -> ""]],
    StringMatchQ[tok, $tomlHex], FromDigits[StringReplace[StringDrop[tok, 2], "_" -> ""], 16],
    StringMatchQ[tok, $tomlOct], FromDigits[StringReplace[StringDrop[tok, 2], "_" -> ""], 8],
    StringMatchQ[tok, $tomlBin], FromDigits[StringReplace[StringDrop[tok, 2], "_" -> ""], 2],
    True, tomlFail[]];

(* one --set argument "KEY=VALUE": {key, value}, or $Failed with the reason in $FlexArmLastError *)
FlexArmSetRule[arg_String] :=
  Module[{pos = StringPosition[arg, "="], key, val = Null, nd, deep = False},
    If[pos === {}, key = blankTrim[arg],
      key = blankTrim[StringTake[arg, pos[[1, 1]] - 1]];
      (* the document v = VALUE may be nested 64 levels deep at most *)
      deep = 1 + valueDepth[blankTrim[StringDrop[arg, pos[[1, 1]]]]] > 64;
      If[!deep, val = FlexArmParseValue[StringDrop[arg, pos[[1, 1]]]]]];
    nd = Length[StringPosition[key, "."]];
    Which[
      pos === {}, setFail[If[key === "", "--set", key], "must be KEY=VALUE, such as plant.stiffness=10"],
      deep, setFail[If[key === "", "--set", key], "the value is nested deeper than 64 levels"],
      nd == 0 && MemberQ[{"name", "description"}, key], {key, val},
      nd == 0 && MemberQ[Join[$sections, $coreSections], key],
        setFail[key, "set one key, such as " <> key <> "." <>
          If[Head[val] === tomlInlineTable && Length[val] > 0, val[[1, 1]], exampleKey[key]]],
      nd == 1 && StringTake[key, 1] =!= "." && StringTake[key, -1] =!= ".", {key, val},
      True, setFail[If[key === "", "(empty key)", key], "must be a key such as plant.stiffness or name"]]];

setFail[key_String, rule_String] := ($FlexArmLastError = key <> ": " <> rule; $Failed);

exampleKey[sec_String] :=
  With[{d = getKey[FlexArmDefaultScenario[], sec], c = Select[$coreKeys, #[[1]] === sec &]},
    Which[sec === "plant", "stiffness", objectQ[d] && d =!= {}, d[[1, 1]], c =!= {}, c[[1, 2]], True, "KEY"]];

$FlexArmVersion = "0.2.0";

(* a JSON and TOML string literal in ASCII; the toml option spells a character above U+FFFF
   \UXXXXXXXX (TOML takes no surrogates), JSON as a surrogate pair *)
Options[FlexArmQuotedString] = {"toml" -> False};
FlexArmQuotedString[s_String, OptionsPattern[]] :=
  If[StringMatchQ[s, RegularExpression["[ !#-\\[\\]-~]*"]],
    (* printable ASCII but quote and backslash, nothing to escape: one test in place of one
       evaluation per character (about 3 ms each under Mathics3) *)
    "\"" <> s <> "\"",
    With[{toml = TrueQ[OptionValue["toml"]]},
      "\"" <> StringJoin[Map[quotedChar[#, toml] &, ToCharacterCode[s]]] <> "\""]];
(* one definition: Mathics3 keeps only one of several that differ by a condition alone *)
quotedChar[c_Integer, toml_] :=
  Which[
    c == 34, "\\\"", c == 92, "\\\\", c == 10, "\\n", c == 9, "\\t", c == 13, "\\r",
    32 <= c && c < 127, FromCharacterCode[c],
    c < 65536, "\\u" <> IntegerString[c, 16, 4],
    toml, "\\U" <> IntegerString[c, 16, 8],
    True, With[{v = c - 65536}, "\\u" <> IntegerString[55296 + Floor[v/1024], 16, 4] <> "\\u" <>
      IntegerString[56320 + Mod[v, 1024], 16, 4]]];

(* a run folder's scenario.json: the layout of FlexArmScenarioJSON, its strings in ASCII *)
FlexArmScenarioFileJSON[sc_List] := Block[{$IterationLimit = Infinity}, fileObject[sc, ""] <> "\n"];
fileObject[rules_List, indent_String] :=
  If[rules === {}, "{}",
    "{\n" <> StringRiffle[
      Map[indent <> "  " <> FlexArmQuotedString[#[[1]]] <> ": " <> fileValue[#[[2]], indent <> "  "] &, rules],
      ",\n"] <> "\n" <> indent <> "}"];
fileValue[v_String, _] := FlexArmQuotedString[v];
fileValue[v_List, indent_String] :=
  If[objectQ[v] && v =!= {}, fileObject[v, indent], "[" <> StringRiffle[Map[fileValue[#, indent] &, v], ", "] <> "]"];
fileValue[v_, indent_String] := jsonScenarioValue[v, indent];

(* the resolved scenario as TOML: the keys of a table, then its sub-tables as [a.b] *)
FlexArmScenarioTOML[sc_List] := Block[{$IterationLimit = Infinity}, tomlOutTable[sc, ""]];
tomlOutTableQ[v_] := ListQ[v] && objectQ[v] && v =!= {};
tomlOutTable[rules_List, prefix_String] :=
  StringJoin[
    Map[tomlOutKey[#[[1]]] <> " = " <> tomlOutValue[#[[2]]] <> "\n" &, Select[rules, !tomlOutTableQ[#[[2]]] &]],
    Map["\n[" <> prefix <> tomlOutKey[#[[1]]] <> "]\n" <> tomlOutTable[#[[2]], prefix <> tomlOutKey[#[[1]]] <> "."] &,
      Select[rules, tomlOutTableQ[#[[2]]] &]]];
tomlOutKey[k_String] := If[k =!= "" && StringMatchQ[k, RegularExpression["[A-Za-z0-9_-]+"]], k,
  FlexArmQuotedString[k, "toml" -> True]];
tomlOutValue[v_String] := FlexArmQuotedString[v, "toml" -> True];
tomlOutValue[v_List] := "[" <> StringRiffle[Map[tomlOutValue, v], ", "] <> "]";
tomlOutValue[v_] := jsonScenarioValue[v, ""];

(* the resolved scenario as JSON, numbers in their shortest round-trip form *)
FlexArmScenarioJSON[sc_List] := Block[{$IterationLimit = Infinity}, jsonObject[sc, ""] <> "\n"];

jsonObject[rules_List, indent_String] :=
  If[rules === {}, "{}",
    "{\n" <> StringRiffle[
      Map[indent <> "  " <> jsonString[#[[1]]] <> ": " <> jsonScenarioValue[#[[2]], indent <> "  "] &, rules],
      ",\n"] <> "\n" <> indent <> "}"];

jsonScenarioValue[v_String, _] := jsonString[v];
jsonScenarioValue[v : (_Real | _Integer), _] :=
  With[{t = shortestNumber[v]}, If[StringContainsQ[t, {".", "e", "n"}], t, t <> ".0"]];
jsonScenarioValue[True, _] := "true";
jsonScenarioValue[False, _] := "false";
jsonScenarioValue[v_List, indent_String] :=
  If[objectQ[v] && v =!= {}, jsonObject[v, indent],
    "[" <> StringRiffle[Map[jsonScenarioValue[#, indent] &, v], ", "] <> "]"];
jsonScenarioValue[_, _] := "null";

parseNumber[s_String] :=
  Module[{m = s, e = "0", parts},
    If[StringContainsQ[m, "e"] || StringContainsQ[m, "E"],
      parts = StringSplit[m, {"e", "E"}]; m = parts[[1]]; e = parts[[2]]];
    If[StringTake[m, 1] === "+", m = StringDrop[m, 1]];
    If[StringTake[e, 1] === "+", e = StringDrop[e, 1]];
    If[StringContainsQ[m, "."] || e =!= "0",
      (* exact decimal, then one rounding to the nearest double, like strtod *)
      With[{v = decimalExact[m] * 10^ToExpression[e]},
        (* below half the smallest subnormal strtod gives zero *)
        If[v != 0 && Abs[v] < 2^-1075, 0., N[v]]],
      ToExpression[m]]];

decimalExact[m_String] :=
  Module[{neg = StringTake[m, 1] === "-", a = If[StringTake[m, 1] === "-", StringDrop[m, 1], m],
          ip = "", fp = "", pos},
    pos = StringPosition[a, "."];
    If[pos === {}, ip = a,
      ip = StringTake[a, pos[[1, 1]] - 1]; fp = StringDrop[a, pos[[1, 1]]]];
    ip = If[ip === "", 0, ToExpression[ip]];
    fp = If[fp === "", 0, ToExpression[fp]/10^StringLength[fp]];
    If[neg, -(ip + fp), ip + fp]];

(* ------------------------------------------------------------------------------------------ *)
(* Model                                                                                       *)
(* ------------------------------------------------------------------------------------------ *)

FlexArmElasticFrequency[sc_List] :=
  Module[{k = FlexArmGet[sc, "plant.stiffness"], jm = FlexArmGet[sc, "plant.motor_inertia"],
          jl = FlexArmGet[sc, "plant.link_inertia"]},
    N[Sqrt[k (1/jm + 1/jl)]]];

FlexArmProjection[v_, r_, {lo_, hi_}] := If[(v <= lo && r < 0) || (v >= hi && r > 0), 0. r, r];

FlexArmClamp[v_, {lo_, hi_}] := Min[Max[v, lo], hi];

(* reference data {offset, {{a, w, phi}, ...}} with empty phases read as zeros *)
refData[sc_List] :=
  Module[{a = FlexArmGet[sc, "reference.amplitudes"], w = FlexArmGet[sc, "reference.frequencies"],
          p = FlexArmGet[sc, "reference.phases"]},
    If[p === {}, p = Table[0., {Length[a]}]];
    {N[FlexArmGet[sc, "reference.offset"]],
     If[a === {}, {}, N[Table[{a[[i]], w[[i]], p[[i]]}, {i, Length[a]}]]]}];

refEval[{off_, terms_}, t_] :=
  Module[{q = off, qd = 0., qdd = 0., sn, cs},
    Scan[
      Function[c,
        sn = Sin[c[[2]] t + c[[3]]]; cs = Cos[c[[2]] t + c[[3]]];
        q = q + c[[1]] sn;
        qd = qd + c[[1]] c[[2]] cs;
        qdd = qdd - c[[1]] c[[2]] c[[2]] sn],
      terms];
    {q, qd, qdd}];

FlexArmReference[sc_List, t_?NumericQ] := refEval[refData[sc], N[t]];

(* The closed-loop right-hand side as a pure function of (x, r), r = {q_d, q_d', q_d''}, with
   every parameter inserted as a literal (fast under Mathics3). *)
derivFunction[sc_List] :=
  With[{jl = FlexArmGet[sc, "plant.link_inertia"], bl = FlexArmGet[sc, "plant.link_damping"],
        jm = FlexArmGet[sc, "plant.motor_inertia"], bm = FlexArmGet[sc, "plant.motor_damping"],
        kk = FlexArmGet[sc, "plant.stiffness"], lam = FlexArmGet[sc, "controller.lambda"],
        ks = FlexArmGet[sc, "controller.k_s"], kpm = FlexArmGet[sc, "controller.k_pm"],
        kdm = FlexArmGet[sc, "controller.k_dm"], gj = FlexArmGet[sc, "adaptation.gamma_J"],
        gb = FlexArmGet[sc, "adaptation.gamma_b"],
        jlo = FlexArmGet[sc, "adaptation.J_bounds"][[1]], jhi = FlexArmGet[sc, "adaptation.J_bounds"][[2]],
        blo = FlexArmGet[sc, "adaptation.b_bounds"][[1]], bhi = FlexArmGet[sc, "adaptation.b_bounds"][[2]]},
    Function[{x, r},
      With[{q = x[[1]], qdot = x[[2]], th = x[[3]], thdot = x[[4]], jh = x[[5]], bh = x[[6]],
            e = x[[1]] - r[[1]], edot = x[[2]] - r[[2]]},
        With[{qdotr = r[[2]] - lam e, qddotr = r[[3]] - lam edot, taus = kk (th - q)},
          With[{s = qdot - qdotr, tausd0 = jh qddotr + bh qdotr},
            With[{thd = q + (tausd0 - ks s)/kk},
              With[{u = taus - kpm (th - thd) - kdm (thdot - qdotr),
                    rj = -gj qddotr s, rb = -gb qdotr s},
                {qdot,
                 (taus - bl qdot)/jl,
                 thdot,
                 (u - bm thdot - taus)/jm,
                 If[(jh <= jlo && rj < 0) || (jh >= jhi && rj > 0), 0., rj],
                 If[(bh <= blo && rb < 0) || (bh >= bhi && rb > 0), 0., rb]}]]]]]]];

(* the controller's signals at one sample, {s, tau_s, tau_s_d, u} (spec/SEMANTICS.md "Model"), as a
   pure function of (x, r) like derivFunction *)
signalFunction[sc_List] :=
  With[{kk = FlexArmGet[sc, "plant.stiffness"], lam = FlexArmGet[sc, "controller.lambda"],
        ks = FlexArmGet[sc, "controller.k_s"], kpm = FlexArmGet[sc, "controller.k_pm"],
        kdm = FlexArmGet[sc, "controller.k_dm"]},
    Function[{x, r},
      With[{q = x[[1]], qdot = x[[2]], th = x[[3]], thdot = x[[4]], jh = x[[5]], bh = x[[6]],
            e = x[[1]] - r[[1]], edot = x[[2]] - r[[2]]},
        With[{qdotr = r[[2]] - lam e, qddotr = r[[3]] - lam edot, taus = kk (th - q)},
          With[{s = qdot - qdotr},
            With[{tausd = jh qddotr + bh qdotr - ks s},
              With[{thd = q + tausd/kk},
                {s, taus, tausd, taus - kpm (th - thd) - kdm (thdot - qdotr)}]]]]]]];

FlexArmSignals[sc_List, t_?NumericQ, x_List] := signalFunction[sc][N[x], FlexArmReference[sc, t]];

FlexArmDynamics[sc_List, t_?NumericQ, x_List] :=
  derivFunction[sc][N[x], FlexArmReference[sc, t]];

(* one RK4 step given the derivative function, the three reference samples and the bounds *)
(* Under Mathics3 a machine overflow gives the symbol Overflow[], which would turn the rest of the
   step into symbolic expressions (and Min/Max on them into a Python error), so a stage that is
   not a vector of numbers ends the step at once with a non-finite state.  (Under Mathematica an
   overflow gives an arbitrary-precision number, which stateFiniteQ reports as non-finite.) *)
$nonFinite = {Indeterminate, Indeterminate, Indeterminate, Indeterminate, Indeterminate, Indeterminate};
stageOK[k_] := NumberQ[Total[k]] || Throw[$nonFinite, "rk4"];

rk4[f_, x_, r0_, rh_, r1_, dt_, {jlo_, jhi_}, {blo_, bhi_}] :=
  Catch[
    Module[{h = 0.5 dt, k1, k2, k3, k4, y},
      k1 = f[x, r0]; stageOK[k1];
      k2 = f[x + h k1, rh]; stageOK[k2];
      k3 = f[x + h k2, rh]; stageOK[k3];
      k4 = f[x + dt k3, r1]; stageOK[k4];
      y = x + (dt/6.) (k1 + 2. k2 + 2. k3 + k4); stageOK[y];
      {y[[1]], y[[2]], y[[3]], y[[4]], Min[Max[y[[5]], jlo], jhi], Min[Max[y[[6]], blo], bhi]}],
    "rk4"];

FlexArmRK4Step[sc_List, t_?NumericQ, x_List] := FlexArmRK4Step[sc, t, x, FlexArmGet[sc, "sim.dt"]];
FlexArmRK4Step[sc_List, t_?NumericQ, x_List, dt_?NumericQ] :=
  Module[{rd = refData[sc], tt = N[t], h = N[dt]},
    rk4[derivFunction[sc], N[x], refEval[rd, tt], refEval[rd, tt + 0.5 h], refEval[rd, tt + h], h,
      FlexArmGet[sc, "adaptation.J_bounds"], FlexArmGet[sc, "adaptation.b_bounds"]]];

(* a state is finite when every entry is a real number of machine range (under Mathematica an
   overflow gives an arbitrary-precision number, under Mathics3 Overflow[]; both count as the
   IEEE infinity they stand for) *)
stateFiniteQ[x_List] := allTrue[x, finiteQ];

(* one trace row at (t_k, x_k) with r = q_d(t_k): the columns of $traceColumns *)
sample[t_, x_, r_, g_] :=
  With[{c = g[x, r]},
    {t, x[[1]], r[[1]], x[[3]], x[[5]], x[[6]], x[[1]] - r[[1]], x[[2]], x[[4]],
     c[[1]], c[[2]], c[[3]], c[[4]]}];

FlexArmSimulate[sc_List] := Block[{$IterationLimit = Infinity}, simulate[sc]];

simulate[sc_List] :=
  Module[{dt = FlexArmGet[sc, "sim.dt"], n, lim = FlexArmGet[sc, "limits.max_deflection"],
          f = derivFunction[sc], g = signalFunction[sc], rd = refData[sc], jb = FlexArmGet[sc, "adaptation.J_bounds"],
          bb = FlexArmGet[sc, "adaptation.b_bounds"], x, nxt, k = 0, tk, r0, rh, r1, rows,
          cols, errs, status = "ok", reason = "", stopTime, m, nc = Length[$traceColumns]},
    n = Round[FlexArmGet[sc, "sim.t_final"]/dt];
    stopTime = n dt;
    x = N[Join[FlexArmGet[sc, "initial.state"], {FlexArmGet[sc, "initial.J_hat"],
          FlexArmGet[sc, "initial.b_hat"]}]];
    (* samples are collected as a linked list {{{}, row0}, row1}, ... and flattened at the end: no
       Part assignment, since under Mathics3 equal Table[0., {n}] results may share storage *)
    rows = {};
    r0 = refEval[rd, 0.];
    rows = {rows, sample[0., x, r0, g]};
    Catch[
      Do[
        (* k1 at t_k = k dt, k2 and k3 at t_k + dt/2, k4 at t_k + dt; the next sample is
           t_(k+1) = (k + 1) dt, which can differ from t_k + dt in the last bit *)
        tk = k dt;
        rh = refEval[rd, tk + 0.5 dt];
        r1 = refEval[rd, tk + dt];
        nxt = Quiet[rk4[f, x, r0, rh, r1, dt, jb, bb]];
        k = k + 1;
        If[tk + dt - k dt != 0, r1 = refEval[rd, k dt]];
        If[!stateFiniteQ[nxt],
          status = "diverged"; reason = "non-finite state"; stopTime = k dt; Throw[k, "stop"]];
        If[lim > 0 && Abs[nxt[[3]] - nxt[[1]]] > lim,
          status = "deflection_limit"; reason = "|theta - q| exceeds limits.max_deflection";
          stopTime = k dt; Throw[k, "stop"]];
        x = nxt; r0 = r1;
        rows = {rows, sample[k dt, x, r1, g]},
        {n}],
      "stop"];
    (* samples 0..m passed *)
    m = If[status === "ok", n, k - 1];
    rows = Partition[Flatten[rows], nc];
    If[Length[rows] =!= m + 1 || !MatrixQ[rows[[All, 1 ;; 7]], NumberQ],
      Message[FlexArmSimulate::cut, Length[rows], m + 1]; Return[$Failed]];
    cols = Table[rows[[All, c]], {c, nc}];
    errs = cols[[7]];
    {"trace" -> Table[$traceColumns[[c]] -> cols[[c]], {c, nc}],
     "summary" -> {"status" -> status, "reason" -> reason, "stop_time" -> N[stopTime],
                   "steps" -> m, "rms_error" -> Sqrt[Total[errs^2]/(m + 1)],
                   "max_abs_error" -> Max[Abs[errs]], "J_hat_final" -> x[[5]],
                   "b_hat_final" -> x[[6]], "q_final" -> x[[1]], "q_dot_final" -> x[[2]],
                   "theta_final" -> x[[3]], "theta_dot_final" -> x[[4]]}}];

(* ------------------------------------------------------------------------------------------ *)
(* Output                                                                                      *)
(* ------------------------------------------------------------------------------------------ *)

(* printf("%.17g") from the exact binary value of x, in integer arithmetic only (exact
   rationals are slow under Mathics3): x = m / 2^k with m = Round[|x| 2^k] an integer (scaling a
   double by a power of two is exact), then d = round(|x| 10^(16 - e)) to 17 significant digits,
   ties to even as glibc rounds, and the digits laid out like %g (trailing zeros dropped). *)
FlexArmFormatNumber[x_Integer] := FlexArmFormatNumber[N[x]];
FlexArmFormatNumber[x_Real] := formatG[x, 17];

(* printf("%.<p>g", x) *)
formatG[x_Real, p_Integer] :=
  Module[{a = Abs[x], k, m, e, d, tz, s, len},
    If[!(a > 0.), Return["0"]];
    If[!(a <= $MaxMachineNumber), Return[If[x < 0., "-inf", "inf"]]];
    k = 60 - Floor[Log[2., a]];
    (* a 2^k is an integer-valued double (a power-of-two scaling is exact), so Floor is exact *)
    m = If[k <= 1000, Floor[a 2.^k], Floor[(a 2.^1000) 2.^(k - 1000)]];
    e = Floor[Log10[a]];
    (* the estimate e is off by one at most, near powers of ten *)
    d = digitsP[m, k, e, p];
    If[d >= 10^p, e = e + 1; d = digitsP[m, k, e, p]];
    If[d < 10^(p - 1), e = e - 1; d = digitsP[m, k, e, p]];
    tz = IntegerExponent[d, 10];
    s = IntegerString[Quotient[d, 10^tz]]; len = p - tz;
    If[x < 0., "-", ""] <>
    Which[
      e < -4 || e >= p,
        StringTake[s, 1] <> If[len > 1, "." <> StringDrop[s, 1], ""] <> "e" <>
          If[e < 0, "-", "+"] <> If[Abs[e] < 10, "0", ""] <> IntegerString[Abs[e]],
      e < 0, "0." <> StringTake[$zeros, -e - 1] <> s,
      len <= e + 1, s <> StringTake[$zeros, e + 1 - len],
      True, StringTake[s, e + 1] <> "." <> StringDrop[s, e + 1]]];

(* the shortest of %.15g, %.16g, %.17g that reads back as x (every decimal of 15 digits or fewer
   survives a round trip through a double, so %.15g is the shortest form when it reads back) *)
shortestNumber[x_Real] :=
  Module[{s15 = formatG[x, 15], s16},
    If[!(Abs[x] <= $MaxMachineNumber), Return[FlexArmFormatNumber[x]]];
    If[readsBackQ[s15, x], Return[s15]];
    s16 = formatG[x, 16];
    If[readsBackQ[s16, x], s16, formatG[x, 17]]];
shortestNumber[x_Integer] := IntegerString[x] /; x >= 0;
shortestNumber[x_Integer] := "-" <> IntegerString[-x];
(* s is formatG's output (digits, a point, an exponent): the package's exact decimal reader, the
   one FlexArmParseValue gives a TOML float to, without the TOML grammar around it *)
readsBackQ[s_String, x_Real] := With[{v = parseNumber[s]}, Head[v] === Real && v - x == 0];

(* non-finite numbers as spec/CLI.md spells them: nan, inf, -inf (Mathics3 gives Overflow[], with
   no sign, for a machine overflow) *)
FlexArmFormatNumber[DirectedInfinity[d_]] := If[TrueQ[Re[d] < 0], "-inf", "inf"];
FlexArmFormatNumber[Overflow[]] := "inf";
FlexArmFormatNumber[x_] := "nan";

(* round(m 2^-k 10^(p - 1 - e)) to the nearest integer, ties to even, in integer arithmetic *)
digitsP[m_, k_, e_, p_] :=
  Module[{num = m If[e <= p - 1, 10^(p - 1 - e), 1] If[k < 0, 2^(-k), 1],
          den = If[e > p - 1, 10^(e - p + 1), 1] If[k > 0, 2^k, 1], q, r},
    {q, r} = QuotientRemainder[num, den];
    If[2 r > den || (2 r == den && OddQ[q]), q + 1, q]];

$zeros = "0000000000000000000000";

(* create a folder and its missing parents one level at a time (Mathics3 10's CreateDirectory
   stops with a Python error on a missing parent) *)
makeDirectories[dir_String] :=
  Module[{full = ExpandFileName[dir], parts, path},
    parts = FileNameSplit[full];
    Do[
      path = FileNameJoin[Take[parts, i]];
      If[StringTake[full, 1] === "/" && StringTake[path, 1] =!= "/", path = "/" <> path];
      If[!DirectoryQ[path], Quiet[CreateDirectory[path]]],
      {i, Length[parts]}];
    DirectoryQ[dir]];

(* write text to a temporary file beside target, then rename it onto target *)
atomicWrite[file_String, text_String] :=
  Module[{dir = DirectoryName[ExpandFileName[file]], tmp, s, r},
    If[dir =!= "" && !DirectoryQ[dir], makeDirectories[dir]];
    tmp = FileNameJoin[{dir, "." <> FileNameTake[file] <> ".tmp" <> ToString[$ProcessID] <>
      ToString[Round[1000000 AbsoluteTime[]]]}];
    s = Quiet[OpenWrite[tmp]];
    If[Head[s] =!= OutputStream, Return[$Failed]];
    WriteString[s, text];
    Close[s];
    (* a checked write: every byte of the text (ASCII) reached the file *)
    If[FileByteCount[tmp] =!= StringLength[text], Quiet[DeleteFile[tmp]]; Return[$Failed]];
    r = Quiet[RenameFile[tmp, ExpandFileName[file], OverwriteTarget -> True]];
    If[!StringQ[r],
      (* Mathics3 has no OverwriteTarget: rename(2) through mv, which replaces atomically *)
      r = If[!FileExistsQ[file], Quiet[RenameFile[tmp, ExpandFileName[file]]],
        If[runWords[{"mv", "-f", tmp, ExpandFileName[file]}] === 0, file,
          (* last resort: not atomic, but never a partly written file *)
          Quiet[DeleteFile[file]]; Quiet[RenameFile[tmp, ExpandFileName[file]]]]]];
    If[StringQ[r], file, Quiet[DeleteFile[tmp]]; $Failed]];

(* run a command given as words through the shell.  Mathics3 10's Run hands the shell the string
   wrapped in double quotes, so there the words are joined as  w1" "w2" "w3 ; Mathematica's Run
   takes a plain command line, so there they are single-quoted. *)
$mathics = StringQ[$Version] && StringContainsQ[$Version, "Mathics"];
runWords[words_List] :=
  If[$mathics,
    If[anyTrue[words, StringContainsQ[#, {"\"", "\\", "$", "`"}] &], 1,
      Run[StringRiffle[words, "\" \""]]],
    Run[StringRiffle[Map[shellQuote, words], " "]]];

shellQuote[s_String] := "'" <> StringReplace[s, "'" -> "'\\''"] <> "'";

(* spec/CLI.md: the one-joint profile's trace, these 13 columns in this order *)
$traceColumns = {"t", "q", "q_ref", "theta", "J_hat", "b_hat", "error", "q_dot", "theta_dot",
  "filtered_error", "elastic_torque", "desired_torque", "motor_torque"};

FlexArmWriteTrace[file_String, result_List] := Block[{$IterationLimit = Infinity}, writeTrace[file, result]];

writeTrace[file_String, result_List] :=
  Module[{tr = getKey[result, "trace"], cols, rows},
    cols = Map[Map[FlexArmFormatNumber, getKey[tr, #]] &, $traceColumns];
    (* row by row with StringJoin: Mathics3 10 cannot Transpose a matrix of strings *)
    rows = Table[StringJoin[Riffle[Map[#[[i]] &, cols], ","], "\n"], {i, Length[cols[[1]]]}];
    atomicWrite[file, StringJoin[Riffle[$traceColumns, ","], "\n", rows]]];

jsonString[s_String] :=
  "\"" <> StringReplace[s, {"\\" -> "\\\\", "\"" -> "\\\"", "\n" -> "\\n", "\t" -> "\\t"}] <> "\"";
jsonValue[v_String] := jsonString[v];
jsonValue[v_Integer] := ToString[v];
jsonValue[v_Real] := If[finiteQ[v], FlexArmFormatNumber[v], "null"];
jsonValue[v_] := "null";

FlexArmSummaryJSON[result_List] :=
  Module[{sm = getKey[result, "summary"]},
    "{\n" <> StringRiffle[
      Map["  " <> jsonString[#[[1]]] <> ": " <>
          jsonValue[#[[2]]] &, sm], ",\n"] <>
    "\n}\n"];

FlexArmWriteSummary[file_String, result_List] := atomicWrite[file, FlexArmSummaryJSON[result]];

End[];

EndPackage[];
