package org.flexarm;

import com.fasterxml.jackson.databind.JsonNode;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;

import java.io.ByteArrayOutputStream;
import java.io.IOException;
import java.io.PrintStream;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.List;
import java.util.stream.Stream;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertNull;
import static org.junit.jupiter.api.Assertions.assertTrue;

/** End-to-end runs of the command line, in-process (exit codes, files, messages). */
class CliTest {

    private record Result(int code, String out, String err) {
    }

    private static Result cli(Path cwd, String... args) {
        ByteArrayOutputStream out = new ByteArrayOutputStream();
        ByteArrayOutputStream err = new ByteArrayOutputStream();
        int code = new Main(cwd, new PrintStream(out, true, StandardCharsets.UTF_8),
                new PrintStream(err, true, StandardCharsets.UTF_8)).run(args);
        return new Result(code, out.toString(StandardCharsets.UTF_8), err.toString(StandardCharsets.UTF_8));
    }

    private static List<String> listing(Path dir) throws IOException {
        try (Stream<Path> s = Files.list(dir)) {
            return s.map(p -> p.getFileName().toString()).sorted().toList();
        }
    }

    @Test
    void embeddedBenchmarkShortHorizonMatchesGoldenHead(@TempDir Path tmp) throws IOException {
        Result r = cli(tmp, "run", "--set", "sim.t_final=0.1");
        assertEquals(Main.EXIT_OK, r.code(), r.err());
        // With --set the default DIR is out/<name>-<SHA-256 of "sim.t_final=0.1", first 8 hex digits>.
        Path dir = tmp.resolve("out").resolve("benchmark-f900840f");
        assertEquals(List.of("scenario.json", "scenario.toml", "summary.json", "trace.csv"), listing(dir), "no temporary files left");
        assertTrue(r.out().contains("RMS error"), r.out());
        assertTrue(r.out().contains("J_hat"), r.out());
        assertTrue(r.out().contains("status     ok"), r.out());

        JsonNode golden = Spec.json(Spec.path("golden", "benchmark.json"));
        JsonNode row200 = golden.get("head").get(200);
        List<String> lines = Files.readAllLines(dir.resolve("trace.csv"));
        assertEquals("t,q,q_ref,theta,J_hat,b_hat,error,q_dot,theta_dot,filtered_error,elastic_torque,desired_torque,"
                + "motor_torque", lines.get(0));
        assertEquals(202, lines.size());
        String[] last = lines.get(201).split(",");
        for (int c = 0; c < 7; c++) {
            assertEquals(row200.get(c + 1).asDouble(), Double.parseDouble(last[c]), 1e-9);
        }
        JsonNode summary = Spec.json(dir.resolve("summary.json"));
        assertEquals(List.of("status", "reason", "stop_time", "steps", "rms_error", "max_abs_error", "J_hat_final",
                "b_hat_final", "q_final", "q_dot_final", "theta_final", "theta_dot_final", "provenance"),
                Spec.JSON.convertValue(summary, java.util.Map.class).keySet().stream().toList());
        assertEquals("ok", summary.get("status").asText());
        assertEquals(200, summary.get("steps").asInt());
        assertEquals(0.1, summary.get("stop_time").asDouble(), 1e-15);
        assertEquals(row200.get(5).asDouble(), summary.get("J_hat_final").asDouble(), 1e-9);
    }

    @Test
    void aRunFolderSaysWhatRan(@TempDir Path tmp) throws IOException {
        // spec/CLI.md "Publishing output": the resolved scenario as TOML and JSON, each reading back
        // as the scenario that ran, and summary.json's provenance with the overrides as given.
        String[] args = {"run", "--set", "sim.t_final=0.01", "--set", "plant.stiffness = 10", "--out", "k10"};
        Result r = cli(tmp, args);
        assertEquals(Main.EXIT_OK, r.code(), r.err());
        Path dir = tmp.resolve("k10");
        JsonNode want = ScenarioLoader.toTree(ScenarioLoader.benchmark(List.of("sim.t_final=0.01", "plant.stiffness = 10")));
        for (String name : List.of("scenario.toml", "scenario.json")) {
            assertEquals(want, ScenarioLoader.toTree(ScenarioLoader.load(dir.resolve(name))), name);
        }
        assertEquals(10.0, want.get("plant").get("stiffness").asDouble());
        JsonNode prov = Spec.json(dir.resolve("summary.json")).get("provenance");
        assertEquals(List.of("scenario", "overrides", "tool", "implementation", "version", "commit", "command"),
                Spec.JSON.convertValue(prov, java.util.Map.class).keySet().stream().toList());
        assertEquals("benchmark", prov.get("scenario").asText());
        assertEquals(List.of("sim.t_final=0.01", "plant.stiffness = 10"), Spec.JSON.convertValue(prov.get("overrides"), List.class));
        assertEquals("flexarm-java", prov.get("tool").asText());
        assertEquals("java", prov.get("implementation").asText());
        assertTrue(prov.get("version").asText().matches("[0-9]+\\.[0-9]+\\.[0-9]+"), prov.toString());
        // the commit java/test.sh built the jar from (null when the build was given none)
        if (Main.COMMIT == null) {
            assertTrue(prov.get("commit").isNull(), prov.toString());
        } else {
            assertEquals(Main.COMMIT, prov.get("commit").asText());
        }
        List<String> command = new java.util.ArrayList<>(List.of("flexarm-java"));
        command.addAll(List.of(args));
        assertEquals(command, Spec.JSON.convertValue(prov.get("command"), List.class));
    }

    @Test
    void theCommitIsFortyHexDigitsOrNull() {
        String sha = "0123456789abcdef0123456789abcdef01234567";
        assertEquals(sha, Main.commitOrNull(sha));
        for (String bad : new String[] {"", "${flexarm.commit}", "HEAD", sha.toUpperCase(), sha + "0", null}) {
            assertNull(Main.commitOrNull(bad), String.valueOf(bad));
        }
    }

    @Test
    void aMisspeltWordGetsTheClosestOneAsThePythonToolSuggestsIt(@TempDir Path tmp) throws IOException {
        String[][] cases = {
            {"plant.stifness: unknown key (did you mean plant.stiffness?)", "run", "--set", "plant.stifness=10"},
            {"plnt.stiffness: unknown key (did you mean plant.stiffness?)", "run", "--set", "plnt.stiffness=10"},
            {"(did you mean benchmark?)", "run", "benchmrk"},
            {"unknown command 'runn' (did you mean run?)", "runn"},
            {"unknown sub-command 'shw' (did you mean show?)", "scenario", "shw"},
            {"flexarm: solver.dt: unknown key", "run", "--set", "solver.dt=1"},
        };
        for (String[] c : cases) {
            Result r = cli(tmp, java.util.Arrays.copyOfRange(c, 1, c.length));
            assertEquals(Main.EXIT_INVALID, r.code(), r.err());
            assertTrue(r.err().contains(c[0]), r.err());
        }
        assertEquals(List.of(), listing(tmp));
        // difflib's ratio 2M/T: "abcd" and "bcde" share the block "bcd"
        assertEquals(0.75, Suggest.similarity("abcd", "bcde"));
        assertEquals(java.util.Optional.empty(), Suggest.closest("xyz", List.of("run", "scenario")));
    }

    @Test
    void fullBenchmarkFromToml(@TempDir Path tmp) {
        Result r = cli(tmp, "run", Spec.path("scenarios", "benchmark.toml").toString(), "--out", "res");
        assertEquals(Main.EXIT_OK, r.code(), r.err());
        assertTrue(r.out().contains("RMS error  0.005961"), r.out());
        assertTrue(r.out().contains("J_hat      0.237432"), r.out());
        assertTrue(r.out().contains("b_hat      0.026717"), r.out());
        JsonNode summary = Spec.json(tmp.resolve("res").resolve("summary.json"));
        JsonNode golden = Spec.json(Spec.path("golden", "benchmark.json")).get("summary");
        for (String key : List.of("rms_error", "J_hat_final", "b_hat_final", "q_final", "theta_dot_final")) {
            assertEquals(golden.get(key).asDouble(), summary.get(key).asDouble(), 1e-9, key);
        }
    }

    @Test
    void invalidInputExitsTwoAndWritesNothing(@TempDir Path tmp) throws IOException {
        Result r = cli(tmp, "run", "--set", "plant.stiffness=-40", "--out", "res");
        assertEquals(Main.EXIT_INVALID, r.code());
        assertTrue(r.err().contains("plant.stiffness: must be > 0 (got -40)"), r.err());
        assertEquals(List.of(), listing(tmp));

        r = cli(tmp, "run", "no-such-file.toml");
        assertEquals(Main.EXIT_INVALID, r.code());
        assertTrue(r.err().contains("no-such-file.toml"), r.err());
        assertEquals(List.of(), listing(tmp));

        assertEquals(Main.EXIT_INVALID, cli(tmp, "run", "--bogus").code());
        assertEquals(Main.EXIT_INVALID, cli(tmp, "run", "--set").code());
        assertEquals(Main.EXIT_INVALID, cli(tmp, "frobnicate").code());
        assertEquals(Main.EXIT_INVALID, cli(tmp).code());
        assertEquals(List.of(), listing(tmp));
    }

    @Test
    void stoppedRunExitsThreeAndStillWrites(@TempDir Path tmp) throws IOException {
        Result r = cli(tmp, "run", "--set", "limits.max_deflection=0.001", "--out", "res");
        assertEquals(Main.EXIT_STOPPED, r.code(), r.err());
        assertTrue(r.out().contains("deflection_limit"), r.out());
        Path dir = tmp.resolve("res");
        assertEquals(List.of("scenario.json", "scenario.toml", "summary.json", "trace.csv"), listing(dir));
        JsonNode summary = Spec.json(dir.resolve("summary.json"));
        assertEquals("deflection_limit", summary.get("status").asText());
        assertEquals("|theta - q| exceeds limits.max_deflection", summary.get("reason").asText());
        int steps = summary.get("steps").asInt();
        assertTrue(steps < 24000);
        assertEquals(steps + 2, Files.readAllLines(dir.resolve("trace.csv")).size());
        assertEquals((steps + 1) * 5e-4, summary.get("stop_time").asDouble(), 1e-15);
    }

    @Test
    void divergedRunExitsThree(@TempDir Path tmp) throws IOException {
        Result r = cli(tmp, "run", "--set=controller.k_pm=1e7", "--out=res");
        assertEquals(Main.EXIT_STOPPED, r.code(), r.err());
        JsonNode summary = Spec.json(tmp.resolve("res").resolve("summary.json"));
        assertEquals("diverged", summary.get("status").asText());
        assertEquals("non-finite state", summary.get("reason").asText());
    }

    @Test
    void rerunReplacesFiles(@TempDir Path tmp) throws IOException {
        assertEquals(Main.EXIT_OK, cli(tmp, "run", "--set", "sim.t_final=0.01", "--out", "res").code());
        assertEquals(Main.EXIT_OK, cli(tmp, "run", "--set", "sim.t_final=0.02", "--out", "res").code());
        assertEquals(42, Files.readAllLines(tmp.resolve("res").resolve("trace.csv")).size());
        assertEquals(List.of("scenario.json", "scenario.toml", "summary.json", "trace.csv"), listing(tmp.resolve("res")));
    }

    @Test
    void scenarioShowAndValidate(@TempDir Path tmp) throws IOException {
        // show prints the resolved scenario as TOML; it reads back to the spec's resolved JSON.
        Result r = cli(tmp, "scenario", "show", Spec.path("scenarios", "soft_joint.toml").toString());
        assertEquals(Main.EXIT_OK, r.code(), r.err());
        assertSameTree(Spec.json(Spec.path("scenarios", "json", "soft_joint.json")), tomlTree(r.out()));

        r = cli(tmp, "scenario", "show");
        assertEquals(Main.EXIT_OK, r.code(), r.err());
        assertSameTree(Spec.json(Spec.path("scenarios", "json", "benchmark.json")), tomlTree(r.out()));
        assertTrue(r.out().contains("stiffness = 40.0            # [N·m/rad]"), r.out());

        r = cli(tmp, "scenario", "show", "heavy_motor", "--set", "plant.stiffness=30");
        assertEquals(Main.EXIT_OK, r.code(), r.err());
        assertEquals(30.0, tomlTree(r.out()).get("plant").get("stiffness").asDouble());

        String rich = Spec.path("scenarios", "rich_excitation.toml").toString();
        r = cli(tmp, "scenario", "validate", rich);
        assertEquals(Main.EXIT_OK, r.code(), r.err());
        assertEquals(rich + ": valid\n", r.out());

        r = cli(tmp, "scenario", "validate", "benchmark", "--set", "controller.lambda=0");
        assertEquals(Main.EXIT_INVALID, r.code());
        assertTrue(r.err().contains("controller.lambda"), r.err());

        assertEquals(Main.EXIT_INVALID, cli(tmp, "scenario").code());
        assertEquals(Main.EXIT_INVALID, cli(tmp, "scenario", "edit").code());
        assertEquals(Main.EXIT_INVALID, cli(tmp, "scenario", "validate").code(), "validate needs SCENARIO");
        assertEquals(Main.EXIT_OK, cli(tmp, "--help").code());
        assertEquals(List.of(), listing(tmp));
    }

    /** A TOML document as a tree (numbers as TOML gives them: compare with {@link #assertSameTree}). */
    static JsonNode tomlTree(String toml) throws IOException {
        return new com.fasterxml.jackson.dataformat.toml.TomlMapper().readTree(toml);
    }

    /** Equal trees, numbers compared by value (TOML 3.0 reads as a decimal, JSON 3.0 as a double). */
    static void assertSameTree(JsonNode expected, JsonNode actual) {
        assertTrue(sameTree(expected, actual), "expected " + expected + " but was " + actual);
    }

    private static boolean sameTree(JsonNode a, JsonNode b) {
        if (a.isObject() && b.isObject()) {
            if (a.size() != b.size()) {
                return false;
            }
            for (var e : a.properties()) {
                if (!b.has(e.getKey()) || !sameTree(e.getValue(), b.get(e.getKey()))) {
                    return false;
                }
            }
            return true;
        }
        if (a.isArray() && b.isArray()) {
            if (a.size() != b.size()) {
                return false;
            }
            for (int i = 0; i < a.size(); i++) {
                if (!sameTree(a.get(i), b.get(i))) {
                    return false;
                }
            }
            return true;
        }
        if (a.isNumber() && b.isNumber()) {
            return a.doubleValue() == b.doubleValue();
        }
        return a.equals(b);
    }
}
