package org.wisardq.brick;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;
import static org.junit.jupiter.api.Assertions.fail;

import java.io.IOException;
import java.nio.charset.StandardCharsets;
import java.nio.file.DirectoryStream;
import java.nio.file.Files;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.Collections;
import java.util.LinkedHashMap;
import java.util.List;
import java.util.Map;
import java.util.function.Consumer;

import org.junit.jupiter.api.DynamicTest;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.TestFactory;
import org.junit.jupiter.api.io.TempDir;

/** The knowledge file: reads what wisardq writes, round trips, resumes exactly, refuses bad input by key. */
class KnowledgeTest {
    @TempDir
    Path tmp;

    /** The full file wisardq would write at the end of a vector (its sections are wisardq's own to_dict output). */
    static Map<String, Object> pythonKnowledge(Replay r) {
        Map<String, Object> cfg = Vectors.obj(r.vector.get("config"));
        Map<String, Object> k = new LinkedHashMap<String, Object>();
        k.put("format", "wisardq-knowledge");
        k.put("version", 1);
        k.put("robot", cfg.get("robot"));
        k.put("encoder", cfg.get("encoder"));
        k.putAll(Vectors.obj(r.expected().get("knowledge")));
        return k;
    }

    static Agent replayed(Replay r) {
        Agent a = new Agent(r.config);
        a.start(r.patterns.get(0));
        Replay.run(a, r, 0, r.cycles());
        return a;
    }

    @TestFactory
    List<DynamicTest> readsWhatWisardqWrites() {
        List<DynamicTest> tests = new ArrayList<DynamicTest>();
        for (final String f : Vectors.agentVectors()) {
            tests.add(DynamicTest.dynamicTest(f, () -> {
                Replay r = new Replay(f);
                String text = Json.writePretty(pythonKnowledge(r));
                Agent loaded = Knowledge.parse(text, f);
                Vectors.assertSame(r.expected().get("knowledge"), Replay.sections(loaded), f);
                Vectors.assertSame(r.vector.get("config"), Vectors.roundTrip(Knowledge.agentConfigJson(loaded.config())), f + " config");
                // and the loaded agent decides exactly like the one that learned it
                Agent learned = replayed(r);
                byte[] probe = r.patterns.get(r.cycles() / 2);
                assertEquals(learned.autowisard().classify(probe), loaded.autowisard().classify(probe));
            }));
        }
        return tests;
    }

    @TestFactory
    List<DynamicTest> writeReadWriteIsIdentical() {
        List<DynamicTest> tests = new ArrayList<DynamicTest>();
        for (final String f : Vectors.agentVectors()) {
            tests.add(DynamicTest.dynamicTest(f, () -> {
                Agent a = replayed(new Replay(f));
                Path p = tmp.resolve("k.json");
                Knowledge.save(p, a);
                String first = new String(Files.readAllBytes(p), StandardCharsets.UTF_8);
                Knowledge.save(p, Knowledge.load(p));
                assertEquals(first, new String(Files.readAllBytes(p), StandardCharsets.UTF_8));
                assertTrue(first.endsWith("}\n") && first.startsWith("{\n \"autowisard\": {"), "sorted keys, indent 1");
            }));
        }
        return tests;
    }

    /** Run half, save to disk, load, restart on the next reading, run the rest == the same without the file. */
    @TestFactory
    List<DynamicTest> resumingFromAFileEqualsRunningOn() {
        List<DynamicTest> tests = new ArrayList<DynamicTest>();
        for (final String f : Vectors.agentVectors()) {
            tests.add(DynamicTest.dynamicTest(f, () -> {
                Replay r = new Replay(f);
                int k = r.cycles() / 2;
                Agent straight = new Agent(r.config);
                straight.start(r.patterns.get(0));
                List<Object> a1 = Replay.run(straight, r, 0, k);
                straight.start(r.patterns.get(k + 1)); // a restart senses again
                List<Object> a2 = Replay.run(straight, r, k + 1, r.cycles());

                Agent first = new Agent(r.config);
                first.start(r.patterns.get(0));
                List<Object> b1 = Replay.run(first, r, 0, k);
                Path p = tmp.resolve(f);
                Knowledge.save(p, first);
                Agent resumed = Knowledge.load(p);
                assertEquals(-1, resumed.state(), "a loaded agent starts from a new reading");
                resumed.start(r.patterns.get(k + 1));
                List<Object> b2 = Replay.run(resumed, r, k + 1, r.cycles());

                Vectors.assertSame(Vectors.roundTrip(a1), Vectors.roundTrip(b1), f + " first half");
                Vectors.assertSame(Vectors.roundTrip(a2), Vectors.roundTrip(b2), f + " after resuming");
                Vectors.assertSame(Replay.sections(straight), Replay.sections(resumed), f + " final knowledge");
                assertFalse(a2.isEmpty());
            }));
        }
        return tests;
    }

    // -- refusals ----------------------------------------------------------------------------------

    private static Map<String, Object> good() {
        return pythonKnowledge(new Replay("agent-paper-ev3-readings.json"));
    }

    @SuppressWarnings("unchecked")
    private static Object at(Map<String, Object> k, String... path) {
        Object v = k;
        for (String p : path) {
            v = v instanceof List ? ((List<Object>) v).get(Integer.parseInt(p)) : ((Map<String, Object>) v).get(p);
        }
        return v;
    }

    private static void refused(String what, Consumer<Map<String, Object>> edit, String... mustMention) {
        Map<String, Object> k = Vectors.obj(Vectors.roundTrip(good()));
        edit.accept(k);
        refusedText(what, Json.writePretty(k), mustMention);
    }

    /** Parsing ``text`` fails with a message that names bad.json and mentions every ``mustMention``. */
    static void refusedText(String what, String text, String... mustMention) {
        try {
            Knowledge.parse(text, "bad.json");
            fail(what + ": accepted");
        } catch (KnowledgeException e) {
            String m = e.getMessage();
            assertTrue(m.startsWith("bad.json: "), what + ": message names the file: " + m);
            for (String s : mustMention) {
                assertTrue(m.contains(s), what + ": message should mention " + s + ": " + m);
            }
        }
    }

    // -- the epsilon schedule (nav-ev3): qlearning.config.epsilon_end / epsilon_cycles, qlearning.steps --

    private static Map<String, Object> scheduled() {
        return Vectors.obj(Vectors.roundTrip(pythonKnowledge(new Replay("agent-nav-ev3-readings.json"))));
    }

    private static void refusedScheduled(String what, Consumer<Map<String, Object>> edit, String... mustMention) {
        Map<String, Object> k = scheduled();
        edit.accept(k);
        refusedText(what, Json.writePretty(k), mustMention);
    }

    @Test
    void aScheduledFileLoadsWithItsClockAndWritesItBack() throws KnowledgeException {
        String text = Json.writePretty(scheduled()) + "\n";
        Agent a = Knowledge.parse(text, "nav.json");
        assertEquals(200, a.q().steps());
        assertEquals(0.02, a.config().qlearning.epsilonEnd, 0.0);
        assertEquals(150, a.config().qlearning.epsilonCycles);
        assertEquals(0.02, a.q().epsilon(), 0.0);
        assertEquals(text, Knowledge.dumps(a));
    }

    @Test
    void anEv3RobotFilesIdentityIsKeptAndWrittenBack() throws KnowledgeException {
        // issue 27: knowledge of an EV3 robot file of Table 4 (wisardq run --robot FILE) names the file it learned on
        Map<String, Object> k = Vectors.obj(Vectors.roundTrip(good()));
        Map<String, Object> rf = new LinkedHashMap<String, Object>();
        rf.put("name", "slow-ev3");
        rf.put("digest", "sha256:0123");
        k.put("robot_file", rf);
        String text = Json.writePretty(k) + "\n";
        Agent a = Knowledge.parse(text, "slow.json");
        assertEquals(rf, a.origin().get("robot_file"));
        assertTrue(Knowledge.dumps(a).contains("\"robot_file\""));
        refused("robot file without a digest", kk -> kk.put("robot_file", Collections.singletonMap("name", "x")),
                "robot_file:", "digest");
        refused("robot file name not a string", kk -> {
            Map<String, Object> bad = new LinkedHashMap<String, Object>();
            bad.put("name", 7);
            bad.put("digest", "d");
            kk.put("robot_file", bad);
        }, "robot_file.name", "a non-empty string");
    }

    @Test
    void paperFilesCarryNoSchedule() {
        Agent a = replayed(new Replay("agent-paper-ev3-readings.json"));
        String text = Knowledge.dumps(a);
        assertFalse(text.contains("\"steps\"") || text.contains("epsilon_end") || text.contains("epsilon_cycles"), text);
        assertEquals(a.config().qlearning.epsilon, a.q().epsilon(), 0.0);
        assertEquals(250, a.q().steps());
    }

    @Test
    void badSchedulesAreNamed() {
        String both = "qlearning.config: expected both epsilon_end and epsilon_cycles, or neither";
        String clock = "qlearning.steps: expected present exactly when qlearning.config has an epsilon schedule";
        refusedScheduled("end without cycles", k -> Vectors.obj(at(k, "qlearning", "config")).remove("epsilon_cycles"), both);
        refusedScheduled("cycles without end", k -> Vectors.obj(at(k, "qlearning", "config")).remove("epsilon_end"), both);
        refusedScheduled("no clock", k -> Vectors.obj(k.get("qlearning")).remove("steps"), clock);
        refused("a clock without a schedule", k -> Vectors.obj(k.get("qlearning")).put("steps", 3), clock);
        refusedScheduled("steps negative", k -> Vectors.obj(k.get("qlearning")).put("steps", -1),
                "qlearning.steps: expected an integer in [0, 4611686018427387904], got -1");
        refusedScheduled("steps boolean", k -> Vectors.obj(k.get("qlearning")).put("steps", true), "qlearning.steps");
        refusedScheduled("steps float", k -> Vectors.obj(k.get("qlearning")).put("steps", 1.0), "qlearning.steps");
        refusedScheduled("end above 1", k -> Vectors.obj(at(k, "qlearning", "config")).put("epsilon_end", 1.5),
                "qlearning.config.epsilon_end: expected a finite number in [0, 1]");
        refusedScheduled("end a string", k -> Vectors.obj(at(k, "qlearning", "config")).put("epsilon_end", "0.02"),
                "qlearning.config.epsilon_end");
        refusedScheduled("cycles 0", k -> Vectors.obj(at(k, "qlearning", "config")).put("epsilon_cycles", 0),
                "qlearning.config.epsilon_cycles: expected an integer in [1, 4611686018427387904]");
        refusedScheduled("cycles float", k -> Vectors.obj(at(k, "qlearning", "config")).put("epsilon_cycles", 2.5),
                "qlearning.config.epsilon_cycles");
    }

    @Test
    void theScheduleIsComputedInTheSpecifiedOrder() {
        // 0.02 + 0.18 * (1 - 2/150) rounds to 0.19760000000000003, not 0.1976 (README section 5)
        assertEquals(0.19760000000000003, QConfig.epsilonAt(0.2, 0.02, 150, 2), 0.0);
        assertEquals(0.2, QConfig.epsilonAt(0.2, 0.02, 0, 7), 0.0);
        assertEquals(0.02, QConfig.epsilonAt(0.2, 0.02, 150, 150), 0.0);
        assertThrows(IllegalArgumentException.class, () -> new QConfig(0.1, 0.9, 0.2, 3, 128, 0, 0.02, 0));
        assertThrows(IllegalArgumentException.class, () -> new QConfig(0.1, 0.9, 0.2, 3, 128, 0, null, 5));
    }

    @Test
    void theGoodFileLoads() throws KnowledgeException {
        assertEquals(AgentConfig.EV3, Knowledge.parse(Json.writePretty(good()), "good.json").config().robot);
    }

    @Test
    void missingAndUnknownKeysAreNamed() {
        refused("missing rng", k -> k.remove("rng"), "(top level)", "rng");
        refused("missing table", k -> Vectors.obj(k.get("qlearning")).remove("table"), "qlearning:", "table");
        refused("unknown key", k -> Vectors.obj(k.get("autowisard")).put("extra", 1), "autowisard:", "unknown: extra");
        refused("unknown config key", k -> Vectors.obj(at(k, "autowisard", "config")).put("bias", 1),
                "autowisard.config:", "unknown: bias");
        // wisardq's optional relative score (docs/autowisard.md #7) is not implemented here: refuse it
        refused("relative score", k -> Vectors.obj(at(k, "autowisard", "config")).put("score", "relative"),
                "autowisard.config:", "unknown: score");
        // nor its recognize-at-the-cap rule (docs/autowisard.md #5)
        refused("recognize at the cap", k -> Vectors.obj(at(k, "autowisard", "config")).put("at_cap", "recognize"),
                "autowisard.config:", "unknown: at_cap");
        // nor bleaching (docs/autowisard.md #4)
        refused("bleaching", k -> Vectors.obj(at(k, "autowisard", "config")).put("bleaching", true),
                "autowisard.config:", "unknown: bleaching");
        refused("unknown reward", k -> Vectors.obj(at(k, "qlearning", "rewards")).put("bump", 1.0), "qlearning.rewards:", "bump");
    }

    @Test
    void wrongTypesAreNamed() {
        refused("string in table", k -> Vectors.list(at(k, "qlearning", "table", "0")).set(1, "x"), "qlearning.table[0][1]");
        refused("boolean as number", k -> Vectors.obj(at(k, "qlearning", "config")).put("alpha", true), "qlearning.config.alpha");
        refused("partial not boolean", k -> Vectors.obj(at(k, "autowisard", "config")).put("partial", "yes"),
                "autowisard.config.partial");
        refused("float as index", k -> Vectors.list(at(k, "autowisard", "mapping", "0")).set(0, 1.0), "autowisard.mapping[0][0]");
        refused("version", k -> k.put("version", 2), "version");
        refused("format", k -> k.put("format", "other"), "format");
        refused("robot", k -> k.put("robot", "nxt"), "robot");
        refused("encoder kind", k -> Vectors.obj(k.get("encoder")).put("kind", "sonar13"), "encoder.kind");
        refused("last_spin", k -> Vectors.obj(k.get("qlearning")).put("last_spin", 0), "qlearning.last_spin");
        refused("actions", k -> Vectors.obj(k.get("qlearning")).put("actions",
                new ArrayList<Object>(Arrays.asList("spin_left", "forward", "spin_right"))), "qlearning.actions");
        refused("rng", k -> Vectors.obj(k.get("rng")).put("qlearning", "0x12"), "rng.qlearning");
        refused("rng type", k -> Vectors.obj(k.get("rng")).put("autowisard", 5), "rng.autowisard");
        refused("negative seed", k -> Vectors.obj(at(k, "autowisard", "config")).put("seed", -1), "autowisard.config.seed");
        refused("seed too big", k -> Vectors.obj(at(k, "qlearning", "config")).put("seed", new java.math.BigInteger("18446744073709551616")),
                "qlearning.config.seed");
    }

    @Test
    void shapesThatDoNotFitTheConfigAreNamed() {
        refused("table rows", k -> Vectors.list(at(k, "qlearning", "table")).remove(0), "qlearning.table", "items");
        refused("row length", k -> Vectors.list(at(k, "qlearning", "table", "0")).add(0.0), "qlearning.table[0]", "3 items");
        refused("counts", k -> Vectors.list(at(k, "autowisard", "counts")).add(1), "autowisard.counts");
        refused("mapping rows", k -> Vectors.list(at(k, "autowisard", "mapping")).remove(0), "autowisard.mapping");
        refused("mapping not a permutation", k -> {
            List<Object> row = Vectors.list(at(k, "autowisard", "mapping", "0"));
            row.set(0, row.get(1));
        }, "autowisard.mapping", "permutation");
        refused("ram index", k -> Vectors.list(at(k, "autowisard", "classes", "0", "0")).set(0, at(k, "autowisard", "config", "rams")),
                "autowisard.classes[0][0][0] (ram)");
        refused("address", k -> Vectors.list(at(k, "autowisard", "classes", "0", "0")).set(1,
                1 << Vectors.i(at(k, "autowisard", "config", "tuple_size"))),
                "autowisard.classes[0][0][1] (address)");
        refused("zero counter", k -> Vectors.list(at(k, "autowisard", "classes", "0", "0")).set(2, 0),
                "autowisard.classes[0][0][2] (value)");
        refused("duplicate cell", k -> {
            List<Object> cells = Vectors.list(at(k, "autowisard", "classes", "0"));
            cells.add(cells.get(0));
        }, "autowisard.classes[0]", "once");
        refused("derived count", k -> Vectors.obj(at(k, "autowisard", "config")).put("w_min_count",
                Vectors.i(at(k, "autowisard", "config", "w_min_count")) - 1),
                "autowisard.config.w_min_count", "derived");
        refused("window", k -> Vectors.obj(at(k, "autowisard", "config")).put("w_min", 0.95), "autowisard.config");
        refused("max_states", k -> Vectors.obj(at(k, "qlearning", "config")).put("max_states", 64), "max_states", "max_classes");
        refused("cell triple", k -> Vectors.list(at(k, "autowisard", "classes", "0", "0")).remove(2), "autowisard.classes[0][0]");
    }

    @Test
    void nanInfinityAndBrokenJsonAreRefused() {
        String text = Json.writePretty(good());
        String alpha = "\"alpha\": 0.1";
        assertTrue(text.contains(alpha));
        refusedText("NaN", text.replace(alpha, "\"alpha\": NaN"), "not valid JSON", "NaN");
        refusedText("Infinity", text.replace(alpha, "\"alpha\": Infinity"), "not valid JSON", "Infinity");
        refusedText("-Infinity", text.replace(alpha, "\"alpha\": -Infinity"), "not valid JSON", "Infinity");
        refusedText("1e999", text.replace(alpha, "\"alpha\": 1e999"), "qlearning.config.alpha", "finite");
        refusedText("truncated", text.substring(0, text.length() / 2), "not valid JSON");
        refusedText("duplicate key", text.replace(alpha, alpha + ", \"alpha\": 0.2"), "duplicate key", "alpha");
        refusedText("top level list", "[1, 2]", "(top level)", "an object");
    }

    @Test
    void fileProblemsAreRefusedWithThePath() throws IOException {
        Path missing = tmp.resolve("missing.json");
        KnowledgeException e = assertThrows(KnowledgeException.class, () -> Knowledge.load(missing));
        assertTrue(e.getMessage().contains("no such knowledge file") && e.getMessage().contains("missing.json"), e.getMessage());
        Path bin = tmp.resolve("binary.json");
        Files.write(bin, new byte[] {'{', (byte) 0xff, (byte) 0xfe, '}'});
        e = assertThrows(KnowledgeException.class, () -> Knowledge.load(bin));
        assertTrue(e.getMessage().contains("not UTF-8"), e.getMessage());
        e = assertThrows(KnowledgeException.class, () -> Knowledge.load(tmp));
        assertTrue(e.getMessage().contains("is a directory"), e.getMessage());
    }

    @Test
    void savingIsAtomicAndLeavesNoTempFiles() throws Exception {
        Agent a = replayed(new Replay("agent-paper-ev3-readings.json"));
        Path p = tmp.resolve("k.json");
        Files.write(p, "old".getBytes(StandardCharsets.UTF_8));
        Knowledge.save(p, a);
        assertEquals(Knowledge.dumps(a), new String(Files.readAllBytes(p), StandardCharsets.UTF_8));
        List<String> names = new ArrayList<String>();
        try (DirectoryStream<Path> ds = Files.newDirectoryStream(tmp)) {
            for (Path x : ds) {
                names.add(x.getFileName().toString());
            }
        }
        assertEquals(Arrays.asList("k.json"), names, "no temp file left behind");
        // a target that cannot be replaced (a non-empty folder) fails without leaving a temp file
        Path dir = tmp.resolve("taken");
        Files.createDirectory(dir);
        Files.write(dir.resolve("x"), new byte[] {1});
        assertThrows(IOException.class, () -> Knowledge.save(dir, a));
        try (DirectoryStream<Path> ds = Files.newDirectoryStream(tmp, "*.tmp")) {
            assertFalse(ds.iterator().hasNext(), "temp file removed after a failed save");
        }
        assertTrue(Files.isReadable(p));
    }
}
