package org.flexarm;

import com.fasterxml.jackson.core.JsonGenerator;
import com.fasterxml.jackson.core.JsonToken;
import com.fasterxml.jackson.databind.SerializerProvider;
import com.fasterxml.jackson.databind.node.JsonNodeType;
import com.fasterxml.jackson.databind.node.ValueNode;

import java.io.IOException;

/**
 * A TOML date or time in a scenario tree ({@code 1979-05-27}, {@code 07:32:00}): a value of no
 * scenario key's type, so every key's type check refuses it with its own rule; it prints as its
 * literal.
 */
final class TomlDateNode extends ValueNode {
    private static final long serialVersionUID = 1L;
    private final String literal;

    TomlDateNode(String literal) {
        this.literal = literal;
    }

    @Override
    public JsonToken asToken() {
        return JsonToken.VALUE_EMBEDDED_OBJECT;
    }

    @Override
    public JsonNodeType getNodeType() {
        return JsonNodeType.POJO;
    }

    @Override
    public String asText() {
        return literal;
    }

    @Override
    public String toString() {
        return literal;
    }

    @Override
    public void serialize(JsonGenerator g, SerializerProvider provider) throws IOException {
        g.writeString(literal);
    }

    @Override
    public boolean equals(Object o) {
        return o instanceof TomlDateNode other && other.literal.equals(literal);
    }

    @Override
    public int hashCode() {
        return literal.hashCode();
    }
}
