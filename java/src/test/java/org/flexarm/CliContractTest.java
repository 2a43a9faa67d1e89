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

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

/** spec/CLI.md, in-process: commands, usage errors, built-in names, the output folder rules. */
class CliContractTest {

    record Result(int code, String out, String err) {
    }

    static Result cli(Path cwd, String... args) {
        ByteArrayOutputStream out = new ByteArrayOutputStream();
        ByteArrayOutputStream err = new ByteArrayOutputStream();
        int code = new Main(cwd, new PrintStream(out, true, StandardCharsets.UTF_8),
                new PrintStream(err, true, StandardCharsets.UTF_8)).run(args);
        return new Result(code, out.toString(StandardCharsets.UTF_8), err.toString(StandardCharsets.UTF_8));
    }

    /** Exit 2 with exactly one line on stderr that contains {@code names}, and nothing written. */
    static void assertInvalid(Path cwd, String names, String... args) throws IOException {
        List<String> before = OutputFolderTest.listing(cwd);
        Result r = cli(cwd, args);
        assertEquals(Main.EXIT_INVALID, r.code(), List.of(args) + ": " + r.err());
        assertEquals(1, r.err().lines().count(), "one line on stderr: " + r.err());
        assertTrue(r.err().contains(names), List.of(args) + ": '" + r.err() + "' lacks " + names);
        assertEquals("", r.out());
        assertEquals(before, OutputFolderTest.listing(cwd), "nothing written");
    }

    @Test
    void helpAndList(@TempDir Path tmp) throws IOException {
        for (String h : List.of("--help", "-h")) {
            Result r = cli(tmp, h);
            assertEquals(Main.EXIT_OK, r.code());
            assertTrue(r.out().startsWith("usage: flexarm run [SCENARIO]"), r.out());
            assertEquals("", r.err());
        }
        assertEquals(Main.EXIT_OK, cli(tmp, "run", "--help").code());
        Result r = cli(tmp, "scenario", "list");
        assertEquals(Main.EXIT_OK, r.code());
        List<String> expected;
        try (var s = Files.list(Spec.path("scenarios"))) {
            expected = s.map(p -> p.getFileName().toString()).filter(n -> n.endsWith(".toml"))
                    .map(n -> n.substring(0, n.length() - 5)).sorted().toList();
        }
        assertEquals(expected, r.out().lines().toList(), "every spec/scenarios file, bundled");
        assertTrue(expected.contains("projection_active"));
    }

    /** Usage and input errors beyond spec/invalid/cli_cases.json (which the contract suite runs through the jar). */
    @Test
    void usageErrors(@TempDir Path tmp) throws IOException {
        assertInvalid(tmp, "missing command");
        assertInvalid(tmp, "--set", "run", "--set", "--out", "x");
        assertInvalid(tmp, "--out", "run", "--out");
        assertInvalid(tmp, "--out", "run", "--out=");
        assertInvalid(tmp, "--out", "run", "--out", "--no-plots");
        assertInvalid(tmp, "--out", "scenario", "show", "--out", "x");
        assertInvalid(tmp, "--no-plots", "scenario", "validate", "benchmark", "--no-plots");
        assertInvalid(tmp, "missing SCENARIO", "scenario", "validate");
        assertInvalid(tmp, "sub-command", "scenario");
        assertInvalid(tmp, "'edit'", "scenario", "edit");
        assertInvalid(tmp, "no arguments", "scenario", "list", "extra");
        assertInvalid(tmp, "nosuch", "run", "nosuch");
        assertInvalid(tmp, "nosuch.toml", "run", "nosuch.toml");
        assertInvalid(tmp, "a.b.c: must be a key such as plant.stiffness or name", "run", "--set", "a.b.c=1");
        assertInvalid(tmp, "controller.inner_loop: " + ScenarioSchema.PROFILE_RULE, "run", "--set",
                "controller.inner_loop=servo_feedforward");
        assertInvalid(tmp, "sim.t_final", "run", "--set", "sim.t_final=6000");
        Files.writeString(tmp.resolve("bad.json"), "{\"plant\": {\"stiffness\": [\n40]}} trailing\n");
        assertInvalid(tmp, "bad.json", "run", "bad.json");
    }

    @Test
    void builtinNamesAndFilesThatWin(@TempDir Path tmp) throws IOException {
        Result r = cli(tmp, "run", "soft_joint", "--set", "sim.t_final=0.05", "--no-plots");
        assertEquals(Main.EXIT_OK, r.code(), r.err());
        assertTrue(r.out().contains("scenario   soft_joint"), r.out());
        Path dir = tmp.resolve("out").resolve("soft_joint-9704c236"); // SHA-256 of "sim.t_final=0.05"
        assertEquals(List.of("scenario.json", "scenario.toml", "summary.json", "trace.csv"), OutputFolderTest.listing(dir));
        assertEquals(List.of("out"), OutputFolderTest.listing(tmp));

        r = cli(tmp, "scenario", "validate", "heavy_motor");
        assertEquals("heavy_motor: valid\n", r.out());
        r = cli(tmp, "scenario", "show", "soft_joint");
        CliTest.assertSameTree(Spec.json(Spec.path("scenarios", "json", "soft_joint.json")), CliTest.tomlTree(r.out()));

        // A folder of a built-in's name does not hide it (out/soft_joint seen from out/).
        r = cli(tmp.resolve("out"), "scenario", "validate", "soft_joint");
        assertEquals("soft_joint: valid\n", r.out(), r.err());
        // A file of a built-in's name wins over the built-in (and is then read as a file).
        Files.writeString(tmp.resolve("soft_joint"), "name = \"mine\"\n");
        assertInvalid(tmp, "soft_joint: must be a .toml or .json file", "scenario", "validate", "soft_joint");
        Files.writeString(tmp.resolve("soft_joint.toml"), "name = \"mine\"\n[plant]\nstiffness = 33\n");
        r = cli(tmp, "scenario", "show", "soft_joint.toml");
        assertEquals(33.0, CliTest.tomlTree(r.out()).get("plant").get("stiffness").asDouble());
    }

    @Test
    void outputFolderMustBeFlexarms(@TempDir Path tmp) throws IOException {
        Path res = Files.createDirectory(tmp.resolve("res"));
        Files.writeString(res.resolve("notes.txt"), "mine");
        Result r = cli(tmp, "run", "--set", "sim.t_final=0.01", "--out", "res");
        assertEquals(Main.EXIT_INVALID, r.code());
        assertTrue(r.err().contains("res: output folder holds files that are not flexarm's outputs"), r.err());
        assertEquals(List.of("notes.txt"), OutputFolderTest.listing(res));
        assertEquals(List.of("res"), OutputFolderTest.listing(tmp), "refused before the run: no temporary folder");

        Files.writeString(tmp.resolve("plain"), "x");
        assertInvalid(tmp, "plain: output folder exists and is not a folder", "run", "--set", "sim.t_final=0.01",
                "--out", "plain");
        Path real = Files.createDirectory(tmp.resolve("real"));
        Files.createSymbolicLink(tmp.resolve("link"), real);
        assertInvalid(tmp, "link: output folder is a symbolic link", "run", "--set", "sim.t_final=0.01", "--out", "link");
        assertEquals(List.of(), OutputFolderTest.listing(real));

        // Only flexarm's outputs: replaced whole, *.png included.
        Path mine = Files.createDirectory(tmp.resolve("mine"));
        Files.writeString(mine.resolve("old.png"), "png");
        Files.writeString(mine.resolve("summary.json"), "{}");
        r = cli(tmp, "run", "--set", "sim.t_final=0.01", "--out", "mine");
        assertEquals(Main.EXIT_OK, r.code(), r.err());
        assertEquals(List.of("scenario.json", "scenario.toml", "summary.json", "trace.csv"), OutputFolderTest.listing(mine));
        JsonNode summary = Spec.json(mine.resolve("summary.json"));
        assertEquals(20, summary.get("steps").asInt());
    }

    @Test
    void stoppedRunIsPublishedWhole(@TempDir Path tmp) throws IOException {
        Result r = cli(tmp, "run", "--set", "limits.max_deflection=0.001", "--out", "res");
        assertEquals(Main.EXIT_STOPPED, r.code());
        Path res = tmp.resolve("res");
        int steps = Spec.json(res.resolve("summary.json")).get("steps").asInt();
        assertEquals(steps + 2, Files.readAllLines(res.resolve("trace.csv")).size());
        assertFalse(r.out().isEmpty());
        assertEquals(List.of("res"), OutputFolderTest.listing(tmp));
    }
}
