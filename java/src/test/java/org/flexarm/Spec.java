package org.flexarm;

import com.fasterxml.jackson.databind.JsonNode;
import com.fasterxml.jackson.databind.ObjectMapper;

import java.io.IOException;
import java.io.UncheckedIOException;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.List;
import java.util.stream.Stream;

/** Access to the shared specification folder (../spec relative to java/). */
final class Spec {
    static final ObjectMapper JSON = new ObjectMapper();

    private Spec() {
    }

    static Path dir() {
        return Path.of(System.getProperty("flexarm.spec.dir", "../spec")).toAbsolutePath().normalize();
    }

    static Path path(String first, String... more) {
        return dir().resolve(Path.of(first, more));
    }

    static JsonNode json(Path file) {
        try {
            return JSON.readTree(file.toFile());
        } catch (IOException e) {
            throw new UncheckedIOException(e);
        }
    }

    static List<Path> files(Path folder, String suffix) {
        try (Stream<Path> s = Files.list(folder)) {
            return s.filter(p -> p.getFileName().toString().endsWith(suffix)).sorted().toList();
        } catch (IOException e) {
            throw new UncheckedIOException(e);
        }
    }
}
