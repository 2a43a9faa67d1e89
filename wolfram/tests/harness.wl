(* Shared test harness for wolfram/tests/*.wl (Mathics3 and Mathematica).
   Each test file sets $testName, Gets this file, calls check[...] and ends with finish[].
   A failure prints what is off; finish[] ends in Quit[1] on any failure, else prints the count
   of checks and ends in Quit[0]. *)

(* Mathics3 counts every lookup of a symbol with a non-literal value against $IterationLimit
   (4096) over a whole top-level evaluation and aborts that evaluation past it; a large integer
   lifts that (Mathics3 refuses Infinity here, though Block[{$IterationLimit = Infinity}, ...]
   works, which is what the package uses internally). *)
$IterationLimit = 1000000000;

$testDir = DirectoryName[$InputFileName];
$wolframDir = ParentDirectory[$testDir];
$specDir = FileNameJoin[{ParentDirectory[$wolframDir], "spec"}];
Get[FileNameJoin[{$wolframDir, "FlexArm.wl"}]];

$checks = 0;
$failures = 0;
$expected = 0;

(* expect[n]: n more checks are to run.  Under Mathics3 an evaluation can be cut short
   ($IterationLimit::itlim) and the script goes on, so finish[] also compares the count. *)
expect[n_Integer] := ($expected = $expected + n);

(* check[label, condition, detail]: detail is only evaluated (and printed) on failure *)
SetAttributes[check, HoldRest];
check[label_, cond_, detail_: ""] :=
  Module[{ok = TrueQ[cond]},
    $checks = $checks + 1;
    If[!ok,
      $failures = $failures + 1;
      Print["FAIL ", $testName, ": ", label, "  ", detail]];
    ok];

(* |a - b| <= tol for two reals *)
closeQ[a_, b_, tol_] := NumberQ[a] && NumberQ[b] && Abs[a - b] <= tol;

getIn[rules_, key_String] := FlexArmGet[rules, key];

finish[] := (
  If[$failures > 0,
    Print[$testName, ": ", $failures, " failed, ", $checks - $failures, " passed"];
    Quit[1]];
  If[$checks == 0, Print[$testName, ": no checks ran"]; Quit[1]];
  If[$checks =!= $expected,
    Print["FAIL ", $testName, ": ", $checks, " checks ran, ", $expected, " expected (an evaluation was cut short?)"];
    Quit[1]];
  Print["PASS ", $testName, ": ", $checks, " checks"];
  Quit[0]);
