(* flexarm_cli.wl -- the driver behind the command line wolfram/flexarm (spec/CLI.md).

   The wrapper has already parsed the command line, resolved SCENARIO to a file and checked that
   file (a regular .json file of at most 1 MiB that passes precheck.awk).  It passes, in the
   environment (so no quoting is involved):
     FLEXARM_COMMAND       run, show or validate
     FLEXARM_SCENARIO      the JSON file to read ("" for the embedded benchmark)
     FLEXARM_LABEL         SCENARIO as the user wrote it (for "SCENARIO: valid")
     FLEXARM_COUNT         validate of several scenarios: how many (else 1), then for each i
                           FLEXARM_LABEL_i (as written), FLEXARM_SCENARIO_i (the file) and
                           FLEXARM_PRECHECK_i (the wrapper's message for a file that failed its
                           checks, else ""); one line each goes to stdout
     FLEXARM_NSET, FLEXARM_SET_1, ...   the --set arguments, KEY=VALUE
     FLEXARM_NARG, FLEXARM_ARG_1, ...   the command line as given (provenance.command)
     FLEXARM_OUT           --out DIR ("" for the default: out/<scenario name>, with --set
                           out/<scenario name>-<hash of the --set texts>)
     FLEXARM_TMP_SUFFIX    the random part of the temporary folder's name
     FLEXARM_TMP_FILE      where this driver notes the temporary folder before it creates it
     FLEXARM_STATUS_FILE   where this driver leaves "CODE", or "CODE\nDIR\nTMP" for a run whose
                           files are complete in TMP, just before it quits
   A run writes trace.csv, summary.json, scenario.toml and scenario.json into TMP = .DIRNAME.tmp-SUFFIX beside DIR; the
   wrapper then swaps TMP in for DIR.  Mathics3 exits 0 even when an evaluation fails, so a
   missing status means failure.  Exit status: 0 ok; 2 invalid input (nothing written); 3 run
   stopped; 1 anything else. *)

(* Mathics3 aborts a top-level evaluation after 4096 lookups of non-literal values *)
$IterationLimit = 1000000000;

$cliDir = DirectoryName[$InputFileName];
Get[FileNameJoin[{$cliDir, "FlexArm.wl"}]];

env[name_String] := With[{v = Environment[name]}, If[StringQ[v], v, ""]];

(* a message is one line: a line break in it (a key may hold one) becomes a space *)
oneLine[s_String] := StringReplace[s, {"\r\n" -> " ", "\n" -> " ", "\r" -> " "}];

cliErr[s_String] := WriteString["stderr", "flexarm: " <> oneLine[s] <> "\n"];

writeText[file_String, text_String] :=
  If[file =!= "",
    With[{s = OpenWrite[file]}, If[Head[s] === OutputStream, WriteString[s, text]; Close[s]]]];

(* exit[code] leaves cliMain (Throw rather than Return: Mathics3's Return does not leave a
   Module from inside Which) *)
exit[code_Integer] := Throw[{code}, "exit"];
invalid[msg_String] := (cliErr["invalid input: " <> msg]; exit[2]);

(* flexarm's outputs (spec/CLI.md): the files any flexarm tool or command writes into a run
   folder, all treated as this tool's own *)
$flexarmOutputs = {"trace.csv", "trace.parquet", "summary.json", "scenario.toml", "scenario.json",
  "report.html", "analysis.json", "analysis.txt"};
flexarmOutputQ[path_String] :=
  With[{name = FileNameTake[path]},
    !DirectoryQ[path] && (MemberQ[$flexarmOutputs, name] ||
      (StringLength[name] > 4 && StringTake[name, -4] === ".png"))];

(* the default DIR (spec/CLI.md, "Publishing output"): out/NAME, or with --set out/NAME-HASH,
   HASH the first 8 hex digits of the SHA-256 of the --set texts as given, joined by a line feed *)
defaultOutDir[name_String, texts_List] :=
  FileNameJoin[{"out", If[texts === {}, name,
    name <> "-" <> StringTake[Hash[StringRiffle[texts, "\n"], "SHA256", "HexString"], 8]]}];

(* spec/CLI.md: DIR belongs to flexarm; refuse one that holds anything else *)
checkOutDir[dir_String] :=
  Module[{entries, others},
    If[FileExistsQ[dir] && !DirectoryQ[dir], invalid[dir <> ": exists and is not a folder (--out DIR)"]];
    If[DirectoryQ[dir],
      entries = Union[FileNames["*", dir], FileNames[".*", dir]];
      others = Select[entries, !flexarmOutputQ[#] &];
      If[others =!= {},
        invalid[dir <> ": holds files that are not flexarm outputs (" <>
          StringRiffle[Map[FileNameTake, Take[others, Min[3, Length[others]]]], ", "] <>
          If[Length[others] > 3, ", ...", ""] <> "); give another --out DIR"]]]];

(* what ran (spec/CLI.md, "Publishing output"): summary.json's provenance object, as JSON text
   indented for a member of the summary *)
provenanceJSON[label_String, setTexts_List, argv_List] :=
  "{\n    \"scenario\": " <> FlexArmQuotedString[label] <> ",\n    \"overrides\": " <> provList[setTexts] <>
  ",\n    \"tool\": \"flexarm-wolfram\",\n    \"implementation\": \"wolfram\",\n    \"version\": " <>
  FlexArmQuotedString[$FlexArmVersion] <> ",\n    \"commit\": " <> commitJSON[env["FLEXARM_COMMIT"]] <> ",\n    \"command\": " <>
  provList[Prepend[argv, "flexarm-wolfram"]] <> "\n  }";
(* the commit the wrapper found (40 hex digits), else null *)
commitJSON[c_String] := If[StringMatchQ[c, RegularExpression["[0-9a-f]{40}"]], "\"" <> c <> "\"", "null"];
provList[{}] := "[]";
provList[items_List] := "[\n" <> StringRiffle[Map["      " <> FlexArmQuotedString[#] &, items], ",\n"] <> "\n    ]";

countOf[name_String] := With[{n = ToExpression[env[name]]}, If[IntegerQ[n], n, 0]];

(* the --set arguments, each read once: {{key, value} or $Failed, its error or ""} *)
readSets[n_] :=
  Table[With[{r = ($FlexArmLastError = ""; FlexArmSetRule[env["FLEXARM_SET_" <> ToString[i]]])},
      {r, If[r === $Failed, $FlexArmLastError, ""]}],
    {i, If[IntegerQ[n], n, 0]}];

(* the scenario of a JSON file ("" for the embedded benchmark) with the --set rules applied (in
   order; the last of one key wins) and validated: the scenario, or $Failed with the reason in
   $FlexArmLastError *)
loadScenario[file_String, sets_List] :=
  Module[{overlay = If[file === "", {}, Quiet[FlexArmScenarioFromJSON[file]]],
          failed = Select[sets, #[[2]] =!= "" &]},
    Which[
      overlay === $Failed, $Failed,
      failed =!= {}, $FlexArmLastError = failed[[1, 2]]; $Failed,
      sets === {}, Quiet[FlexArmScenario[overlay]],
      True, Quiet[FlexArmSet[overlay, Map[#[[1, 1]] -> #[[1, 2]] &, sets]]]]];

(* scenario validate of several: one line each, "LABEL: valid" or "LABEL: invalid: KEY: RULE";
   2 if any is invalid *)
validateEach[n_Integer, sets_List] :=
  Module[{code = 0, label, pre, line},
    Do[
      label = env["FLEXARM_LABEL_" <> ToString[i]];
      pre = env["FLEXARM_PRECHECK_" <> ToString[i]];
      line = Which[
        pre =!= "", code = 2; label <> ": invalid: " <> pre,
        loadScenario[env["FLEXARM_SCENARIO_" <> ToString[i]], sets] === $Failed,
          code = 2; label <> ": invalid: " <> $FlexArmLastError,
        True, label <> ": valid"];
      WriteString["stdout", oneLine[line] <> "\n"],
      {i, n}];
    code];

cliMain[] := Catch[
  Module[{cmd = env["FLEXARM_COMMAND"], file = env["FLEXARM_SCENARIO"], label = env["FLEXARM_LABEL"],
          count = ToExpression[env["FLEXARM_COUNT"]], sets = readSets[ToExpression[env["FLEXARM_NSET"]]],
          sc, out, parent, base, tmp, res, sm, status, trace, summary},
    If[cmd === "validate" && IntegerQ[count] && count > 1, exit[validateEach[count, sets]]];

    (* the scenario, the overrides, then validation; nothing is written before this passes *)
    sc = loadScenario[file, sets];
    If[sc === $Failed, invalid[$FlexArmLastError]];

    Which[
      cmd === "validate", WriteString["stdout", label <> ": valid\n"]; exit[0],
      cmd === "show", WriteString["stdout", FlexArmScenarioJSON[sc]]; exit[0],
      cmd =!= "run", cliErr["unknown command '" <> cmd <> "'"]; exit[2]];

    out = env["FLEXARM_OUT"];
    If[out === "", out = defaultOutDir[FlexArmGet[sc, "name"],
      Table[env["FLEXARM_SET_" <> ToString[i]], {i, If[IntegerQ[#], #, 0] &[ToExpression[env["FLEXARM_NSET"]]]}]]];
    out = StringReplace[out, RegularExpression["/+$"] -> ""];
    If[out === "", out = "/"];
    If[FileNameTake[out] === "." || FileNameTake[out] === ".." || out === "/",
      invalid[out <> ": give a folder of its own (--out DIR)"]];
    checkOutDir[out];

    (* the temporary folder beside DIR, noted for the wrapper before it exists *)
    parent = DirectoryName[out]; base = FileNameTake[out];
    If[parent === "", parent = "."];
    tmp = FileNameJoin[{parent, "." <> base <> ".tmp-" <> env["FLEXARM_TMP_SUFFIX"]}];
    writeText[env["FLEXARM_TMP_FILE"], tmp];
    If[!DirectoryQ[parent], FlexArm`Private`makeDirectories[parent]];
    If[!DirectoryQ[parent] || FileExistsQ[tmp] || Quiet[CreateDirectory[tmp]] === $Failed || !DirectoryQ[tmp],
      cliErr["error: cannot create the folder " <> tmp]; exit[1]];

    res = FlexArmSimulate[sc];
    If[!ListQ[res], cliErr["error: the simulation failed"]; exit[1]];
    trace = FlexArmWriteTrace[FileNameJoin[{tmp, "trace.csv"}], res];
    summary = FlexArm`Private`atomicWrite[FileNameJoin[{tmp, "summary.json"}],
      StringDrop[FlexArmSummaryJSON[res], -3] <> ",\n  \"provenance\": " <>
      provenanceJSON[label, Table[env["FLEXARM_SET_" <> ToString[i]], {i, countOf["FLEXARM_NSET"]}],
        Table[env["FLEXARM_ARG_" <> ToString[i]], {i, countOf["FLEXARM_NARG"]}]] <> "\n}\n"];
    If[!StringQ[trace] || !StringQ[summary],
      cliErr["error: cannot write " <> If[StringQ[trace], "summary.json", "trace.csv"] <> " in " <> tmp];
      exit[1]];
    (* the resolved scenario beside the trace; each reads back as the scenario that ran *)
    Do[If[!StringQ[FlexArm`Private`atomicWrite[FileNameJoin[{tmp, f[[1]]}], f[[2]][sc]]],
        cliErr["error: cannot write " <> f[[1]] <> " in " <> tmp]; exit[1]],
      {f, {{"scenario.toml", FlexArmScenarioTOML}, {"scenario.json", FlexArmScenarioFileJSON}}}];

    sm = FlexArmGet[res, "summary"];
    status = FlexArmGet[sm, "status"];
    WriteString["stdout",
      FlexArmGet[sc, "name"] <> ": " <> status <> If[status === "ok", "", " (" <> FlexArmGet[sm, "reason"] <> ")"] <>
      ", " <> ToString[FlexArmGet[sm, "steps"]] <> " steps to t = " <> FlexArmFormatNumber[FlexArmGet[sm, "stop_time"]] <>
      " s\n" <>
      "  rms error " <> FlexArmFormatNumber[FlexArmGet[sm, "rms_error"]] <> " rad, max |error| " <>
      FlexArmFormatNumber[FlexArmGet[sm, "max_abs_error"]] <> " rad\n" <>
      "  J_hat " <> FlexArmFormatNumber[FlexArmGet[sm, "J_hat_final"]] <> " kg m^2, b_hat " <>
      FlexArmFormatNumber[FlexArmGet[sm, "b_hat_final"]] <> " N m s/rad\n"];
    {If[status === "ok", 0, 3], out, tmp}],
  "exit"];

$cliResult = cliMain[];
(* leave the status where the wrapper looks for it, then quit with it *)
If[!ListQ[$cliResult] || !IntegerQ[$cliResult[[1]]], $cliResult = {1}];
writeText[env["FLEXARM_STATUS_FILE"], StringRiffle[Map[ToString, $cliResult], "\n"] <> "\n"];
Quit[$cliResult[[1]]];
