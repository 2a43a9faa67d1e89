package org.flexarm;

/**
 * An invalid scenario: the message names the dotted key and the broken rule, for example
 * {@code plant.stiffness: must be > 0 (got -40)}.
 */
public final class ScenarioException extends IllegalArgumentException {
    private static final long serialVersionUID = 1L;

    private final String key;
    private final String rule;

    /**
     * @param key    dotted key of the offending entry, e.g. {@code plant.stiffness}
     * @param rule   the rule it breaks, in words, e.g. {@code must be > 0}
     * @param detail what was found instead (may be empty), e.g. {@code got -40}
     */
    public ScenarioException(String key, String rule, String detail) {
        super(key + ": " + rule + (detail == null || detail.isEmpty() ? "" : " (" + detail + ")"));
        this.key = key;
        this.rule = rule;
    }

    public ScenarioException(String key, String rule) {
        this(key, rule, "");
    }

    /** The dotted key of the offending entry. */
    public String key() {
        return key;
    }

    /** The broken rule, in words. */
    public String rule() {
        return rule;
    }
}
