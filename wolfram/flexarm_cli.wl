(* flexarm_cli.wl -- the command line of spec/SEMANTICS.md, run by the wrapper wolfram/flexarm.

     flexarm run [SCENARIO.json] [--set KEY=VALUE ...] [--out DIR]

   The wrapper passes the arguments in the environment (FLEXARM_ARGC, FLEXARM_ARG_1, ...), so no
   quoting is involved, and FLEXARM_STATUS_FILE, where this script writes its exit status before
   it quits: Mathics3 exits 0 even when an evaluation fails, so a missing status means failure.
   Exit status: 0 ok; 2 invalid input (nothing written); 3 run stopped (trace and summary still
   written); 1 anything else (usage, I/O). *)

(* Mathics3 aborts a top-level evaluation after 4096 lookups of non-literal values *)
$IterationLimit = 1000000000;

$cliDir = DirectoryName[$InputFileName];
Get[FileNameJoin[{$cliDir, "FlexArm.wl"}]];

(* Mathics3 10 has no StringStartsQ *)
startsQ[s_String, p_String] := StringLength[s] >= StringLength[p] && StringTake[s, StringLength[p]] === p;

cliErr[s_String] := WriteString["stderr", "flexarm: " <> s <> "\n"];

$usage = "usage: flexarm run [SCENARIO.json] [--set KEY=VALUE ...] [--out DIR]\n" <>
  "  SCENARIO  a scenario in the JSON form (spec/scenarios/json/*.json); default: the benchmark\n" <>
  "  --set     override one dotted key before validation, e.g. --set plant.stiffness=10,\n" <>
  "            --set adaptation.J_bounds=[0.1,2], --set sim.t_final=0.1 (the first 200 steps)\n" <>
  "  --out     output folder (default out/<scenario name>/): trace.csv and summary.json\n" <>
  "exit status: 0 ok, 2 invalid input, 3 run stopped (diverged or safety limit), 1 other errors\n";

(* leave the status where the wrapper looks for it, then quit with it *)
cliQuit[code_Integer] := (
  With[{f = Environment["FLEXARM_STATUS_FILE"]},
    If[StringQ[f] && f =!= "",
      With[{s = OpenWrite[f]}, If[Head[s] === OutputStream, WriteString[s, ToString[code]]; Close[s]]]]];
  Quit[code]);

cliArgs[] :=
  Module[{n = Environment["FLEXARM_ARGC"]},
    If[!StringQ[n], {},
      Table[With[{a = Environment["FLEXARM_ARG_" <> ToString[i]]}, If[StringQ[a], a, ""]],
        {i, ToExpression[n]}]]];

(* {scenarioFile or None, {key -> value, ...}, outDir or None}, or {"usage", message} *)
parseArgs[args_List] :=
  Catch[
    Module[{rest, file = None, sets = {}, out = None, a, kv, pos},
      If[args === {} || MemberQ[{"-h", "--help", "help"}, args[[1]]], Throw[{"help"}, "args"]];
      If[args[[1]] =!= "run", Throw[{"usage", "unknown command '" <> args[[1]] <> "'"}, "args"]];
      rest = Rest[args];
      While[rest =!= {},
        a = First[rest]; rest = Rest[rest];
        Which[
          MemberQ[{"-h", "--help"}, a], Throw[{"help"}, "args"],
          a === "--set" || startsQ[a, "--set="],
            If[a === "--set",
              If[rest === {}, Throw[{"usage", "--set needs KEY=VALUE"}, "args"]];
              kv = First[rest]; rest = Rest[rest],
              kv = StringDrop[a, 6]];
            pos = StringPosition[kv, "="];
            If[pos === {} || pos[[1, 1]] == 1,
              Throw[{"usage", "--set needs KEY=VALUE, got '" <> kv <> "'"}, "args"]];
            sets = Append[sets, StringTake[kv, pos[[1, 1]] - 1] ->
              FlexArmParseValue[StringDrop[kv, pos[[1, 1]]]]],
          a === "--out" || startsQ[a, "--out="],
            If[a === "--out",
              If[rest === {}, Throw[{"usage", "--out needs a folder"}, "args"]];
              out = First[rest]; rest = Rest[rest],
              out = StringDrop[a, 6]];
            If[out === "", Throw[{"usage", "--out needs a folder"}, "args"]],
          startsQ[a, "-"] && a =!= "-",
            Throw[{"usage", "unknown option '" <> a <> "'"}, "args"],
          file =!= None, Throw[{"usage", "more than one scenario: '" <> file <> "', '" <> a <> "'"}, "args"],
          True, file = a]];
      {file, sets, out}],
    "args"];

(* exit[code] leaves cliMain (Throw rather than Return: Mathics3's Return does not leave a
   Module from inside Which) *)
exit[code_Integer] := Throw[code, "exit"];

cliMain[] := Catch[
  Module[{p = parseArgs[cliArgs[]], file, sets, out, overlay, sc, res, sm, status, trace, summary},
    If[p === {"help"}, WriteString["stdout", $usage]; exit[0]];
    If[p[[1]] === "usage", cliErr[p[[2]]]; WriteString["stderr", $usage]; exit[1]];
    {file, sets, out} = p;

    (* the scenario: a JSON file, else the embedded benchmark *)
    overlay = Which[
      file =!= None && StringQ[FileExtension[file]] && ToLowerCase[FileExtension[file]] === "toml",
        cliErr["invalid input: " <> file <> ": the Wolfram implementation reads the JSON form " <>
          "of a scenario (spec/scenarios/json/<name>.json), not TOML"];
        exit[2],
      file =!= None,
        Quiet[FlexArmScenarioFromJSON[file]],
      FileExistsQ[FileNameJoin[{ParentDirectory[$cliDir], "spec", "scenarios", "json", "benchmark.json"}]],
        Quiet[FlexArmScenarioFromJSON[FileNameJoin[{ParentDirectory[$cliDir], "spec", "scenarios", "json",
          "benchmark.json"}]]],
      True, {}];
    If[overlay === $Failed, cliErr["invalid input: " <> $FlexArmLastError]; exit[2]];

    (* overrides, then validation; nothing is written before this passes *)
    sc = Quiet[If[sets === {}, FlexArmScenario[overlay], FlexArmSet[overlay, sets]]];
    If[sc === $Failed, cliErr["invalid input: " <> $FlexArmLastError]; exit[2]];

    If[out === None, out = FileNameJoin[{"out", FlexArmGet[sc, "name"]}]];
    res = FlexArmSimulate[sc];
    If[!ListQ[res], cliErr["error: the simulation failed"]; exit[1]];
    trace = FlexArmWriteTrace[FileNameJoin[{out, "trace.csv"}], res];
    summary = FlexArmWriteSummary[FileNameJoin[{out, "summary.json"}], res];
    If[!StringQ[trace] || !StringQ[summary],
      cliErr["error: cannot write " <> FileNameJoin[{out, "trace.csv"}] <> " and summary.json"];
      exit[1]];

    sm = FlexArmGet[res, "summary"];
    status = FlexArmGet[sm, "status"];
    WriteString["stdout",
      FlexArmGet[sc, "name"] <> ": " <> status <> If[status === "ok", "", " (" <> FlexArmGet[sm, "reason"] <> ")"] <>
      ", " <> ToString[FlexArmGet[sm, "steps"]] <> " steps to t = " <> FlexArmFormatNumber[FlexArmGet[sm, "stop_time"]] <>
      " s\n" <>
      "  rms error " <> FlexArmFormatNumber[FlexArmGet[sm, "rms_error"]] <> " rad, max |error| " <>
      FlexArmFormatNumber[FlexArmGet[sm, "max_abs_error"]] <> " rad\n" <>
      "  J_hat " <> FlexArmFormatNumber[FlexArmGet[sm, "J_hat_final"]] <> " kg m^2, b_hat " <>
      FlexArmFormatNumber[FlexArmGet[sm, "b_hat_final"]] <> " N m s/rad\n" <>
      "  wrote " <> trace <> ", " <> summary <> "\n"];
    If[status === "ok", 0, 3]],
  "exit"];

$cliCode = cliMain[];
cliQuit[If[IntegerQ[$cliCode], $cliCode, 1]];
