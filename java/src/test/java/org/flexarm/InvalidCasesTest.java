package org.flexarm;

import com.fasterxml.jackson.databind.JsonNode;
import org.junit.jupiter.api.io.TempDir;
import org.junit.jupiter.params.ParameterizedTest;
import org.junit.jupiter.params.provider.Arguments;
import org.junit.jupiter.params.provider.MethodSource;

import java.io.ByteArrayOutputStream;
import java.io.IOException;
import java.io.PrintStream;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.List;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

/** Every case of spec/invalid/cases.json is rejected with a message that names its key. */
class InvalidCasesTest {

    static List<Arguments> cases() {
        JsonNode doc = Spec.json(Spec.path("invalid", "cases.json"));
        List<Arguments> out = new ArrayList<>();
        for (JsonNode c : doc.get("cases")) {
            out.add(Arguments.of(c.get("name").asText(), c.get("key").asText(), c.get("rule").asText(),
                    c.get("overlay")));
        }
        assertFalse(out.isEmpty());
        return out;
    }

    @ParameterizedTest(name = "{0}")
    @MethodSource("cases")
    void rejectedByTheLoader(String name, String key, String rule, JsonNode overlay) {
        ScenarioException e = assertThrows(ScenarioException.class, () -> ScenarioLoader.fromTree(overlay));
        assertTrue(e.getMessage().contains(key), name + ": message '" + e.getMessage() + "' lacks " + key);
        assertEquals(key, e.key(), name + ": " + e.getMessage());
    }

    @ParameterizedTest(name = "{0}")
    @MethodSource("cases")
    void rejectedByTheCommandLineWritingNothing(String name, String key, String rule, JsonNode overlay,
                                                @TempDir Path tmp) throws IOException {
        Path file = tmp.resolve(name + ".json");
        Files.writeString(file, overlay.toString());
        Path outDir = tmp.resolve("out");
        ByteArrayOutputStream out = new ByteArrayOutputStream();
        ByteArrayOutputStream err = new ByteArrayOutputStream();
        int code = new Main(tmp, new PrintStream(out, true, StandardCharsets.UTF_8),
                new PrintStream(err, true, StandardCharsets.UTF_8))
                .run("run", file.toString(), "--out", outDir.toString());
        assertEquals(Main.EXIT_INVALID, code, name);
        assertTrue(err.toString(StandardCharsets.UTF_8).contains(key), name + ": " + err);
        assertFalse(Files.exists(outDir), name + ": output folder was created");
        assertFalse(Files.exists(tmp.resolve("out")), name);
    }
}
