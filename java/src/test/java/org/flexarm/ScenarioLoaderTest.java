package org.flexarm;

import com.fasterxml.jackson.databind.JsonNode;
import com.fasterxml.jackson.databind.node.ObjectNode;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;
import org.junit.jupiter.params.ParameterizedTest;
import org.junit.jupiter.params.provider.MethodSource;

import java.io.IOException;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.List;
import java.util.Map;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertDoesNotThrow;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

class ScenarioLoaderTest {

    static List<Path> tomlScenarios() {
        return Spec.files(Spec.path("scenarios"), ".toml");
    }

    @ParameterizedTest(name = "{0}")
    @MethodSource("tomlScenarios")
    void tomlAndResolvedJsonAgree(Path toml) {
        String stem = toml.getFileName().toString().replace(".toml", "");
        Path json = Spec.path("scenarios", "json", stem + ".json");
        Scenario fromToml = ScenarioLoader.load(toml);
        Scenario fromJson = ScenarioLoader.load(json);
        assertEquals(fromJson, fromToml);
        // The resolved form is exactly the spec's fully resolved JSON.
        assertEquals(Spec.json(json), ScenarioLoader.toTree(fromToml));
        // And it reads back to the same scenario.
        assertEquals(fromToml, ScenarioLoader.fromTree(ScenarioLoader.toTree(fromToml)));
    }

    @Test
    void defaultsComeFromTheSchema() {
        ObjectNode defaults = ScenarioLoader.defaults();
        JsonNode schema = Spec.json(Spec.path("schema", "scenario.schema.json"));
        for (Map.Entry<String, JsonNode> section : schema.get("properties").properties()) {
            JsonNode prop = section.getValue();
            if (prop.has("properties")) {
                for (Map.Entry<String, JsonNode> key : prop.get("properties").properties()) {
                    assertEquals(key.getValue().get("default"), defaults.get(section.getKey()).get(key.getKey()),
                            section.getKey() + "." + key.getKey());
                }
            } else {
                assertEquals(prop.get("default"), defaults.get(section.getKey()), section.getKey());
            }
        }
        // The defaults are the lesson's benchmark, apart from the name's description.
        Scenario empty = ScenarioLoader.fromTree(Spec.JSON.createObjectNode());
        Scenario benchmark = ScenarioLoader.benchmark();
        assertEquals("benchmark", empty.name());
        assertEquals("", empty.description());
        assertEquals(benchmark.plant(), empty.plant());
        assertEquals(benchmark.gains(), empty.gains());
        assertEquals(benchmark.adaptation(), empty.adaptation());
        assertEquals(benchmark.initial(), empty.initial());
        assertEquals(benchmark.reference(), empty.reference());
        assertEquals(benchmark.sim(), empty.sim());
        assertEquals(24000, empty.sim().steps());
    }

    /** Each numeric bound the schema states is enforced, with the dotted key in the message. */
    @Test
    void schemaRangesAreEnforced() {
        JsonNode schema = Spec.json(Spec.path("schema", "scenario.schema.json"));
        int checked = 0;
        for (Map.Entry<String, JsonNode> section : schema.get("properties").properties()) {
            JsonNode props = section.getValue().get("properties");
            if (props == null) {
                continue;
            }
            for (Map.Entry<String, JsonNode> key : props.properties()) {
                String dotted = section.getKey() + "." + key.getKey();
                JsonNode p = key.getValue();
                if (p.has("exclusiveMinimum")) {
                    double bound = p.get("exclusiveMinimum").asDouble();
                    assertRejected(dotted, bound);
                    assertRejected(dotted, bound - 1.0);
                    checked++;
                }
                if (p.has("minimum")) {
                    double bound = p.get("minimum").asDouble();
                    assertRejected(dotted, bound - 1e-3);
                    assertDoesNotThrow(() -> set(dotted + "=" + bound), dotted);
                    checked++;
                }
                if ("number".equals(p.path("type").asText())) {
                    assertRejected(dotted, "\"x\"", "must be a number");
                    assertRejected(dotted, "true", "must be a number");
                    assertRejected(dotted, "NaN", "must be finite");
                    assertRejected(dotted, "Infinity", "must be finite");
                }
            }
        }
        assertEquals(14, checked);
    }

    private static Scenario set(String... assignments) {
        return ScenarioLoader.benchmark(List.of(assignments));
    }

    private static void assertRejected(String key, double value) {
        assertRejected(key, Double.toString(value), key);
    }

    private static void assertRejected(String key, String value, String expected) {
        ScenarioException e = assertThrows(ScenarioException.class, () -> set(key + "=" + value), key + "=" + value);
        assertTrue(e.getMessage().startsWith(key + ": "), e.getMessage());
        assertTrue(e.getMessage().contains(expected), e.getMessage());
    }

    @Test
    void messageNamesKeyRuleAndValue() {
        ScenarioException e = assertThrows(ScenarioException.class, () -> set("plant.stiffness=-40"));
        assertEquals("plant.stiffness: must be > 0 (got -40)", e.getMessage());
        assertEquals("plant.stiffness", e.key());
        assertEquals("must be > 0", e.rule());
    }

    @Test
    void overridesNumbersAndLists() {
        Scenario sc = set("plant.stiffness=10", "reference.amplitudes=[0.1, 2]", "reference.frequencies=[1,2]",
                "reference.phases=[]", "sim.t_final=0.1", "name=custom");
        assertEquals(10.0, sc.plant().stiffness());
        assertArrayEquals(new double[] {0.1, 2.0}, sc.reference().amplitudes());
        assertArrayEquals(new double[] {0.0, 0.0}, sc.reference().phases());
        assertEquals(200, sc.sim().steps());
        assertEquals("custom", sc.name());
    }

    @Test
    void integersAreNumbersBooleansAndStringsAreNot() {
        assertEquals(40.0, set("plant.stiffness=40").plant().stiffness());
        assertEquals(12.0, ScenarioLoader.fromTree(parse("{\"sim\": {\"t_final\": 12}}")).sim().tFinal());
        assertRejected("plant.stiffness", "true", "must be a number");
        assertRejected("plant.stiffness", "\"40\"", "must be a number");
        assertRejected("adaptation.J_bounds", "[0.05, true]", "must be a list of numbers");
        assertRejected("adaptation.J_bounds", "0.05", "must be a list of numbers");
        assertRejected("name", "3", "must be a string");
        assertRejected("name", "a b", "must match");
        assertRejected("description", "[1]", "must be a string");
        assertRejected("plant", "3", "must be a table");
    }

    @Test
    void badOverrides() {
        assertThrows(ScenarioException.class, () -> set("plant.stiffness"));
        assertThrows(ScenarioException.class, () -> set("=3"));
        assertThrows(ScenarioException.class, () -> set("plant..stiffness=3"));
        ScenarioException e = assertThrows(ScenarioException.class, () -> set("name.first=3"));
        assertEquals("name", e.key());
        e = assertThrows(ScenarioException.class, () -> set("plant.stifness=3"));
        assertEquals("plant.stifness", e.key());
        assertEquals("unknown key", e.rule());
        e = assertThrows(ScenarioException.class, () -> set("solver.dt=3"));
        assertEquals("solver", e.key());
    }

    @Test
    void crossFieldRules() {
        assertEquals("sim.dt", assertThrows(ScenarioException.class, () -> set("sim.dt=0.012")).key());
        assertDoesNotThrow(() -> set("sim.dt=0.01", "sim.t_final=12"));
        assertEquals("sim.t_final", assertThrows(ScenarioException.class,
                () -> set("sim.dt=1e-6", "sim.t_final=60")).key());
        assertDoesNotThrow(() -> set("sim.t_final=12.000000001"));
        assertEquals("initial.J_hat", assertThrows(ScenarioException.class, () -> set("initial.J_hat=0.01")).key());
        assertDoesNotThrow(() -> set("initial.J_hat=2.0"));
        assertDoesNotThrow(() -> set("initial.state=[0,0,0.1,0]", "limits.max_deflection=0.1"));
        assertEquals("adaptation.b_bounds", assertThrows(ScenarioException.class,
                () -> set("adaptation.b_bounds=[-1, 2]", "initial.b_hat=0")).key());
        assertEquals("reference.phases", assertThrows(ScenarioException.class,
                () -> set("reference.phases=[0]")).key());
    }

    @Test
    void filesOfBothFormats(@TempDir Path tmp) throws IOException {
        Path toml = tmp.resolve("s.toml");
        Files.writeString(toml, "name = \"t1\"\n[plant]\nstiffness = 20   # integer-valued float\n"
                + "[sim]\nt_final = 1\n");
        Scenario sc = ScenarioLoader.load(toml);
        assertEquals("t1", sc.name());
        assertEquals(20.0, sc.plant().stiffness());
        assertEquals(2000, sc.sim().steps());

        Files.writeString(toml, "[plant]\nstiffness = nan\n");
        assertEquals("plant.stiffness", assertThrows(ScenarioException.class, () -> ScenarioLoader.load(toml)).key());
        Files.writeString(toml, "[plant]\nstiffness = inf\n");
        assertEquals("plant.stiffness", assertThrows(ScenarioException.class, () -> ScenarioLoader.load(toml)).key());
        Files.writeString(toml, "[plant\n");
        assertThrows(ScenarioException.class, () -> ScenarioLoader.load(toml));

        Path json = tmp.resolve("s.json");
        Files.writeString(json, "{\"plant\": {\"stiffness\": 20, \"stiffness\": 30}}");
        assertThrows(ScenarioException.class, () -> ScenarioLoader.load(json));
        Files.writeString(json, "[1, 2]");
        assertThrows(ScenarioException.class, () -> ScenarioLoader.load(json));
        assertThrows(ScenarioException.class, () -> ScenarioLoader.load(tmp.resolve("missing.json")));
    }

    @Test
    void recordsAreImmutable() {
        Scenario sc = ScenarioLoader.benchmark();
        double[] a = sc.reference().amplitudes();
        a[0] = 99;
        assertEquals(0.5, sc.reference().amplitudes()[0]);
        double[] source = {0.5};
        Reference r = new Reference(source, new double[] {1.0}, new double[0], 0.0);
        source[0] = 7;
        assertEquals(0.5, r.amplitudes()[0]);
    }

    private static JsonNode parse(String json) {
        try {
            return Spec.JSON.readTree(json);
        } catch (IOException e) {
            throw new AssertionError(e);
        }
    }
}
