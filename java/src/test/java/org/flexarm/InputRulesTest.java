package org.flexarm;

import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;

import java.io.IOException;
import java.io.RandomAccessFile;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.List;

import static org.junit.jupiter.api.Assertions.assertDoesNotThrow;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

/** spec/CLI.md, "Reading input" and "--set KEY=VALUE": one test per class of rule. */
class InputRulesTest {

    private static ScenarioException rejected(Path file) {
        return assertThrows(ScenarioException.class, () -> ScenarioLoader.load(file), file.toString());
    }

    private static ScenarioException rejectedSet(String... sets) {
        return assertThrows(ScenarioException.class, () -> ScenarioLoader.benchmark(List.of(sets)), List.of(sets).toString());
    }

    private static Path write(Path dir, String name, String text) throws IOException {
        Path p = dir.resolve(name);
        Files.writeString(p, text, StandardCharsets.UTF_8);
        return p;
    }

    @Test
    void fileKindByExtensionInAnyCase(@TempDir Path tmp) throws IOException {
        String toml = "[plant]\nstiffness = 30\n";
        String json = "{\"plant\": {\"stiffness\": 30}}";
        for (String name : List.of("a.toml", "b.TOML", "c.Toml")) {
            assertEquals(30.0, ScenarioLoader.load(write(tmp, name, toml)).plant().stiffness(), name);
        }
        for (String name : List.of("a.json", "b.JSON", "c.Json")) {
            assertEquals(30.0, ScenarioLoader.load(write(tmp, name, json)).plant().stiffness(), name);
        }
        // The extension decides, not the content: JSON text in a .toml file is not TOML.
        assertTrue(rejected(write(tmp, "json-in.toml", json)).getMessage().contains("is not valid TOML"));
        for (String name : List.of("s.txt", "s.yaml", "s", "s.toml.bak", "s.jsonl")) {
            ScenarioException e = rejected(write(tmp, name, toml));
            assertEquals(tmp.resolve(name).toString(), e.key());
            assertEquals("must be a .toml or .json file", e.rule());
        }
    }

    @Test
    void onlyRegularFiles(@TempDir Path tmp) throws Exception {
        Path dir = Files.createDirectory(tmp.resolve("folder.toml"));
        assertEquals("must be a regular file", rejected(dir).rule());
        Path zero = Path.of("/dev/zero");
        if (Files.exists(zero)) {
            assertEquals("must be a regular file", rejected(zero).rule());
        }
        Path fifo = tmp.resolve("pipe.json");
        Process p = new ProcessBuilder("mkfifo", fifo.toString()).start();
        if (p.waitFor() == 0) {
            // Refused without opening it (opening a FIFO with no writer would block).
            assertEquals("must be a regular file", rejected(fifo).rule());
        }
        // A link to a regular file is read like the file.
        Path target = write(tmp, "real.toml", "[plant]\nstiffness = 25\n");
        Path link = Files.createSymbolicLink(tmp.resolve("link.toml"), target);
        assertEquals(25.0, ScenarioLoader.load(link).plant().stiffness());
        assertEquals("no such scenario file", rejected(tmp.resolve("missing.json")).rule());
    }

    @Test
    void sizeCapOfOneMebibyte(@TempDir Path tmp) throws IOException {
        String body = "{\"plant\": {\"stiffness\": 30}}";
        Path exact = tmp.resolve("exact.json");
        Files.writeString(exact, body + " ".repeat(ScenarioLoader.MAX_FILE_BYTES - body.length()));
        assertEquals(ScenarioLoader.MAX_FILE_BYTES, Files.size(exact));
        assertEquals(30.0, ScenarioLoader.load(exact).plant().stiffness());
        Path over = tmp.resolve("over.json");
        Files.writeString(over, body + " ".repeat(ScenarioLoader.MAX_FILE_BYTES - body.length() + 1));
        ScenarioException e = rejected(over);
        assertEquals(over.toString(), e.key());
        assertTrue(e.rule().contains("at most 1 MiB"), e.getMessage());
        // A sparse 64 GiB file is refused at once: its size is known without reading it.
        Path huge = tmp.resolve("huge.toml");
        try (RandomAccessFile f = new RandomAccessFile(huge.toFile(), "rw")) {
            f.setLength(64L << 30);
        }
        long start = System.nanoTime();
        assertTrue(rejected(huge).rule().contains("at most 1 MiB"));
        assertTrue(System.nanoTime() - start < 2_000_000_000L, "the size check read the file");
    }

    @Test
    void syntaxAndTrailingContent(@TempDir Path tmp) throws IOException {
        for (String text : List.of("{\"plant\": {}} x", "{} {}", "{}}", "{\"a\": 1,}", "{\"plant\": {\"stiffness\": 30}} []",
                "{", "", "   ")) {
            ScenarioException e = rejected(write(tmp, "bad.json", text));
            assertEquals(tmp.resolve("bad.json").toString(), e.key(), text);
        }
        assertDoesNotThrow(() -> ScenarioLoader.load(write(tmp, "ok.json", "{\"plant\": {}}\n\n  ")));
        for (String text : List.of("[plant\n", "a = = 1\n", "[plant]\nstiffness = 30 40\n", "stiffness = \"x\n")) {
            ScenarioException e = rejected(write(tmp, "bad.toml", text));
            assertEquals(tmp.resolve("bad.toml").toString(), e.key(), text);
            assertTrue(e.rule().contains("is not valid TOML"), e.getMessage());
        }
    }

    @Test
    void nestingDepth(@TempDir Path tmp) throws IOException {
        // Deeper than the schema allows: a type error of that key.
        assertEquals("plant.stiffness", rejected(write(tmp, "a.json", "{\"plant\": {\"stiffness\": [[40]]}}")).key());
        assertEquals("adaptation.J_bounds", rejected(write(tmp, "b.toml", "[adaptation]\nJ_bounds = [[0.1], [2]]\n")).key());
        assertEquals("must be a number", rejected(write(tmp, "c.json", "{\"plant\": {\"stiffness\": {\"a\": 1}}}")).rule());
        // Deeper than 64 levels: refused naming the file, in both formats.
        String deep = "[".repeat(70) + "]".repeat(70);
        ScenarioException e = rejected(write(tmp, "deep.json", "{\"plant\": {\"stiffness\": " + deep + "}}"));
        assertEquals(tmp.resolve("deep.json").toString(), e.key());
        assertTrue(e.rule().contains("64"), e.getMessage());
        e = rejected(write(tmp, "deep.toml", "[plant]\nstiffness = " + deep + "\n"));
        assertEquals(tmp.resolve("deep.toml").toString(), e.key());
        assertTrue(e.rule().contains("64"), e.getMessage());
        // A hundred thousand levels do not overflow the stack.
        e = rejected(write(tmp, "deeper.json", "[".repeat(100_000)));
        assertTrue(e.rule().contains("64"), e.getMessage());
    }

    @Test
    void duplicateKeysNameTheKey(@TempDir Path tmp) throws IOException {
        String[][] cases = {
            {"a.json", "{\"plant\": {\"stiffness\": 20, \"stiffness\": 30}}", "plant.stiffness"},
            {"b.json", "{\"name\": \"x\", \"name\": \"y\"}", "name"},
            {"c.json", "{\"plant\": {}, \"plant\": {}}", "plant"},
            {"a.toml", "[plant]\nstiffness = 20\nlink_inertia = 0.3\nstiffness = 30\n", "plant.stiffness"},
            {"b.toml", "[plant]\nstiffness = 20\n[sim]\ndt = 1e-3\n[plant]\nlink_inertia = 0.3\n", "plant"},
            {"c.toml", "plant.stiffness = 20\nplant.stiffness = 30\n", "plant.stiffness"},
            {"d.toml", "plant = {stiffness = 20, stiffness = 30}\n", "plant.stiffness"},
            {"e.toml", "name = \"a\" # one\n\"name\" = 'b'\n", "name"},
            {"f.toml", "description = \"\"\"\nname = 1\n\"\"\"\n[reference]\namplitudes = [\n 0.5, # [rad]\n 0.2]\n"
                    + "amplitudes = []\n", "reference.amplitudes"},
        };
        for (String[] c : cases) {
            ScenarioException e = rejected(write(tmp, c[0], c[1]));
            assertEquals(c[2] + ": duplicate key", e.getMessage(), c[0]);
        }
    }

    @Test
    void numbers(@TempDir Path tmp) throws IOException {
        assertEquals(40.0, ScenarioLoader.load(write(tmp, "i.json", "{\"plant\": {\"stiffness\": 40}}")).plant().stiffness());
        assertEquals(40.0, ScenarioLoader.load(write(tmp, "i.toml", "plant.stiffness = 40\n")).plant().stiffness());
        for (String v : List.of("true", "\"40\"", "[40]", "null")) {
            assertEquals("must be a number", rejected(write(tmp, "n.json", "{\"plant\": {\"stiffness\": " + v + "}}")).rule(), v);
        }
        for (String v : List.of("true", "'40'", "[40]", "2020-01-01")) {
            assertEquals("must be a number", rejected(write(tmp, "n.toml", "plant.stiffness = " + v + "\n")).rule(), v);
        }
        // A TOML date or time is a value of no key's type.
        ScenarioException e = rejected(write(tmp, "d.toml", "description = 1979-05-27T07:32:00Z\n"));
        assertEquals("description", e.key());
        assertTrue(e.getMessage().contains("a TOML date or time 1979-05-27T07:32Z"), e.getMessage());
        assertEquals("reference.amplitudes", rejected(write(tmp, "l.toml", "[reference]\namplitudes = [0.5, 07:32:00]\n")).key());
    }

    @Test
    void overflowAndHugeIntegers(@TempDir Path tmp) throws IOException {
        for (String ext : List.of(".json", ".toml")) {
            for (String v : List.of("1e400", "-1e400", "1.5e308999")) {
                Path f = write(tmp, "o" + ext, ext.equals(".json") ? "{\"reference\": {\"offset\": " + v + "}}"
                        : "reference.offset = " + v + "\n");
                ScenarioException e = rejected(f);
                assertEquals("reference.offset: must be a finite number (got " + (v.startsWith("-") ? "-" : "")
                        + (ext.equals(".json") ? "Infinity" : new java.math.BigDecimal(v.replace("-", "")).toString())
                        + ")", e.getMessage(), v + ext);
            }
            for (String v : List.of("9007199254740993", "-9007199254740993", "123456789012345678901234567890")) {
                Path f = write(tmp, "h" + ext, ext.equals(".json") ? "{\"reference\": {\"offset\": " + v + "}}"
                        : "reference.offset = " + v + "\n");
                ScenarioException e = rejected(f);
                assertEquals("reference.offset", e.key(), v);
                assertEquals("must be an integer of magnitude at most 2^53", e.rule(), v);
            }
            Path ok = write(tmp, "k" + ext, ext.equals(".json") ? "{\"reference\": {\"offset\": 9007199254740992}}"
                    : "reference.offset = 9007199254740992\n");
            assertEquals(0x1p53, ScenarioLoader.load(ok).reference().offset(), ext);
            Path list = write(tmp, "l" + ext, ext.equals(".json") ? "{\"reference\": {\"amplitudes\": [0.5, 1e400]}}"
                    : "reference.amplitudes = [0.5, 1e400]\n");
            assertEquals("reference.amplitudes", rejected(list).key());
        }
        assertEquals("must be a finite number", rejectedSet("plant.stiffness=1e400").rule());
        assertEquals("must be an integer of magnitude at most 2^53", rejectedSet("reference.offset=9007199254740993").rule());
    }

    @Test
    void whitespaceInKeys(@TempDir Path tmp) throws IOException {
        ScenarioException e = rejected(write(tmp, "w.json", "{\"plant\": {\" stiffness\": 30}}"));
        assertEquals("plant. stiffness: unknown key (did you mean plant.stiffness?)", e.getMessage());
        e = rejected(write(tmp, "w2.json", "{\"plant \": {}}"));
        assertEquals("plant : unknown key (did you mean plant?)", e.getMessage());
        Scenario sc = ScenarioLoader.benchmark(List.of("  plant.stiffness  =  30  ", "sim.t_final= 1", " name =my_run"));
        assertEquals(30.0, sc.plant().stiffness());
        assertEquals(2000, sc.sim().steps());
        assertEquals("my_run", sc.name());
    }

    /** spec/CLI.md, "--set in the ports": numbers, booleans, strings and flat lists; other bracketed or quoted values are refused. */
    @Test
    void setValuesByThePortsRule() {
        ScenarioException e = rejectedSet("plant.stiffness=10 abc");
        assertEquals("plant.stiffness: must be a number (got '10 abc')", e.getMessage());
        assertEquals("plant.stiffness: must be a number (got '10 # c')", rejectedSet("plant.stiffness=10 # c").getMessage());
        assertEquals("run_2", ScenarioLoader.benchmark(List.of("name=run_2")).name());
        assertEquals("run 2", ScenarioLoader.benchmark(List.of("description=run 2")).description());
        assertEquals("1979-05-27", ScenarioLoader.benchmark(List.of("description=1979-05-27")).description());
        assertEquals("a=b \"\u00e9\"", ScenarioLoader.benchmark(List.of("description=\"a=b \\\"\\u00e9\\\"\"")).description());
        assertEquals("quoted", ScenarioLoader.benchmark(List.of("name='quoted'")).name());
        assertEquals(1e-3, ScenarioLoader.benchmark(List.of("sim.dt=1e-3", "sim.t_final=1")).sim().dt());
        Scenario sc = ScenarioLoader.benchmark(List.of("reference.amplitudes=[0.5,\n 0.2]", "reference.frequencies=[1, 2]"));
        assertEquals(0.2, sc.reference().amplitudes()[1]);
        assertEquals("must be a number", rejectedSet("plant.stiffness=true").rule());
        assertEquals("must be a number", rejectedSet("plant.stiffness=\"10\"").rule());
        assertEquals("must be a number", rejectedSet("plant.stiffness=").rule());
        assertEquals("must be a number", rejectedSet("plant.stiffness=1_000").rule());
        assertEquals("must be a number", rejectedSet("plant.stiffness=inf").rule());
        for (String v : List.of("[1, 2", "{a = 1}", "[[1]]", "[1, [2]]", "[1, {}]", "[null]", "[NaN]", "\"\"\"x\"\"\"",
                "'''x'''", "'a", "\"\\ud800\"", "[0.5, # x\n 0.2]", "\"a\" b")) {
            e = rejectedSet("description=" + v);
            assertEquals("description", e.key(), v);
            assertEquals(ScenarioLoader.SET_RULE, e.rule(), v);
        }
        // The last of a key wins.
        assertEquals(25.0, ScenarioLoader.benchmark(List.of("plant.stiffness=10", "plant.stiffness=25")).plant().stiffness());
    }

    @Test
    void setKeyRules(@TempDir Path tmp) throws IOException {
        String rule = "must be a key such as plant.stiffness or name";
        for (String key : List.of("a.b.c", "plant.stiffness.x", ".stiffness", "plant.", "plant..stiffness", "foo", "stiffness")) {
            ScenarioException e = rejectedSet(key + "=1");
            assertEquals(key + ": " + rule, e.getMessage());
        }
        assertEquals("--set", rejectedSet("=1").key());
        assertEquals("plant.stiffness", rejectedSet("plant.stiffness").key(), "no '='");
        // A whole section cannot be set.
        for (String v : List.of("{stiffness=10}", "3", "{}")) {
            ScenarioException e = rejectedSet("plant=" + v);
            assertEquals("plant", e.key());
            assertTrue(e.rule().startsWith("set one key, such as plant."), e.getMessage());
        }
        assertEquals("sim", rejectedSet("sim={dt=1e-3}").key());
        assertEquals("name", rejectedSet("name.first=x").key());
        assertEquals("solver.dt: unknown key", rejectedSet("solver.dt=1").getMessage()); // as the Python tool names it
        // A section is never reset by --set: the file's other keys stay.
        Path f = write(tmp, "s.toml", "[plant]\nlink_inertia = 0.5\n");
        Scenario sc = ScenarioLoader.load(f, List.of("plant.stiffness=30"));
        assertEquals(0.5, sc.plant().linkInertia());
        assertEquals(30.0, sc.plant().stiffness());
    }

    @Test
    void stepAndTraceLimits() {
        // N = 10,000,000 steps: 10,000,001 samples, the most a trace may hold.
        assertDoesNotThrow(() -> ScenarioLoader.benchmark(List.of("sim.t_final=5000")));
        ScenarioException e = rejectedSet("sim.t_final=5000.0005");
        assertEquals("sim.t_final", e.key());
        assertTrue(e.getMessage().contains("10,000,002 samples"), e.getMessage());
        assertTrue(e.getMessage().contains("GB"), "names the size it would need: " + e.getMessage());
        e = rejectedSet("sim.dt=1e-6", "sim.t_final=60");
        assertEquals("sim.t_final", e.key());
        assertTrue(e.getMessage().contains("50,000,000"), e.getMessage());
    }
}
