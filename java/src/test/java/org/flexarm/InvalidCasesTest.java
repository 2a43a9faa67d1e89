package org.flexarm;

import com.fasterxml.jackson.databind.JsonNode;
import org.junit.jupiter.params.ParameterizedTest;
import org.junit.jupiter.params.provider.Arguments;
import org.junit.jupiter.params.provider.MethodSource;

import java.util.ArrayList;
import java.util.List;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

/**
 * Every case of spec/invalid/cases.json is rejected by the loader with a message that names its key
 * (through the command line, exit 2 and nothing written: tests/cross_language/test_agreement.py,
 * test_every_invalid_case_is_rejected_by_every_cli).
 */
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
}
