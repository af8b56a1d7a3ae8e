package org.wisardq.brick;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;
import static org.junit.jupiter.api.Assertions.fail;

import java.io.File;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.LinkedHashMap;
import java.util.Map;
import java.util.concurrent.TimeUnit;
import java.util.function.Consumer;

import org.junit.jupiter.api.Assumptions;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.io.TempDir;

/** The knowledge file's optional "preset" and "settings" (what it was learned with): read, kept, written back. */
class KnowledgeOriginTest {
    @TempDir
    Path tmp;

    private static Map<String, Object> good() {
        return Vectors.obj(Vectors.roundTrip(KnowledgeTest.pythonKnowledge(new Replay("agent-paper-ev3-readings.json"))));
    }

    private static Map<String, Object> withOrigin() {
        Map<String, Object> k = good();
        Map<String, Object> settings = new LinkedHashMap<String, Object>();
        settings.put("qlearning.alpha", 0.2);
        settings.put("autowisard.theta", Json.NULL);
        settings.put("autowisard.partial", Boolean.FALSE);
        settings.put("autowisard.tuple_size", 2);
        settings.put("autowisard.score", "fired");
        k.put("preset", "paper-ev3");
        k.put("settings", settings);
        return Vectors.obj(Vectors.roundTrip(k));
    }

    @Test
    void presetAndSettingsAreKeptAndWrittenBackByteForByte() throws Exception {
        String text = Json.writePretty(withOrigin()) + "\n";
        Agent a = Knowledge.parse(text, "k.json");
        assertEquals("paper-ev3", a.origin().get("preset"));
        Map<String, Object> s = Vectors.obj(a.origin().get("settings"));
        assertEquals(5, s.size());
        assertTrue(s.get("autowisard.theta") == Json.NULL);
        assertEquals(text, Knowledge.dumps(a));
        Path p = tmp.resolve("k.json");
        Knowledge.save(p, a);
        assertEquals(text, new String(Files.readAllBytes(p), StandardCharsets.UTF_8));
    }

    @Test
    void filesWithoutThemStillLoadAndGetNone() throws Exception {
        String text = Json.writePretty(good()) + "\n";
        Agent a = Knowledge.parse(text, "old.json");
        assertTrue(a.origin().isEmpty());
        assertFalse(Knowledge.dumps(a).contains("\"preset\""));
        assertFalse(Knowledge.dumps(a).contains("\"settings\""));
        assertEquals(text, Knowledge.dumps(a));
    }

    @Test
    void badPresetOrSettingsAreNamed() {
        refused("preset not a string", k -> k.put("preset", 7), "preset: expected a preset name", "got 7");
        refused("preset null", k -> k.put("preset", Json.NULL), "preset: expected a preset name", "got null");
        refused("empty preset", k -> k.put("preset", ""), "preset: expected a preset name");
        refused("settings a list", k -> k.put("settings", new java.util.ArrayList<Object>()),
                "settings: expected an object of SECTION.FIELD: value");
        refused("key without section", k -> Vectors.obj(k.get("settings")).put("alpha", 0.1),
                "settings: expected SECTION.FIELD keys", "alpha");
        refused("value an object", k -> Vectors.obj(k.get("settings")).put("qlearning.gamma",
                new LinkedHashMap<String, Object>()), "settings.qlearning.gamma: expected null, true, false");
        refused("a near miss of the key", k -> k.put("presets", "paper-ev3"), "(top level)", "unknown: presets");
    }

    private static void refused(String what, Consumer<Map<String, Object>> edit, String... mustMention) {
        Map<String, Object> k = withOrigin();
        edit.accept(k);
        KnowledgeTest.refusedText(what, Json.writePretty(k), mustMention);
    }

    /** A file `wisardq run --set ...` wrote loads here and is written back unchanged (needs -Dwisardq.bin). */
    @Test
    void readsAndWritesBackWhatWisardqRunWrites() throws Exception {
        String bin = System.getProperty("wisardq.bin", "");
        Assumptions.assumeTrue(!bin.isEmpty() && new File(bin).canExecute(), "-Dwisardq.bin not given: skipped");
        Path out = tmp.resolve("run");
        Process run = new ProcessBuilder(bin, "run", "--robot", "ev3", "--cycles", "60", "--seed", "3", "--set",
                "qlearning.epsilon=0.05", "--set", "robot.touch_reach_m=0.02", "--out", out.toString(), "--quiet")
                .redirectErrorStream(true).redirectOutput(tmp.resolve("run.log").toFile()).start();
        assertTrue(run.waitFor(300, TimeUnit.SECONDS), "wisardq run finished");
        assertEquals(0, run.exitValue(), new String(Files.readAllBytes(tmp.resolve("run.log")), StandardCharsets.UTF_8));
        Path k = out.resolve("knowledge.json");
        Agent a = Knowledge.load(k);
        assertEquals("paper-ev3", a.origin().get("preset"));
        Map<String, Object> s = Vectors.obj(a.origin().get("settings"));
        assertEquals(0.05, (Double) s.get("qlearning.epsilon"), 0.0);
        assertEquals(0.05, a.config().qlearning.epsilon, 0.0);
        assertEquals(new String(Files.readAllBytes(k), StandardCharsets.UTF_8), Knowledge.dumps(a));
    }
}
