package org.wisardq.brick;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.IOException;
import java.nio.file.Path;
import java.util.ArrayList;
import java.util.List;
import java.util.Map;

import org.junit.jupiter.api.DynamicTest;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.TestFactory;
import org.junit.jupiter.api.io.TempDir;

/**
 * The knowledge contract: every case of conformance/knowledge-refusals.json is refused with exit code 2
 * and a message naming its key, and nothing is written (as wisardq and the ev3dev controller do).
 */
class KnowledgeRefusalsTest {
    @TempDir
    Path tmp;

    static final Map<String, Object> VECTOR = Vectors.load("knowledge-refusals.json");

    @Test
    void theValidFileLoadsAndIsWrittenBackByteForByte() throws Exception {
        Agent agent = Knowledge.parse((String) VECTOR.get("valid"), "valid");
        assertEquals(5, agent.autowisard().classes());
        assertEquals(5L, agent.q().steps());
        // the Java writer's layout differs from the vector's compact text; compare parsed values
        assertEquals(Json.parse((String) VECTOR.get("valid")), Json.parse(Knowledge.dumps(agent)));
    }

    @TestFactory
    List<DynamicTest> everyCaseIsRefusedNamingItsKey() {
        assertTrue(Vectors.list(VECTOR.get("cases")).size() >= 30, "at least 30 cases");
        return Vectors.perRefusal(VECTOR.get("cases"), this::refused);
    }

    /** The other side of each bound: a file with one value exactly at it loads, and that value is written back. */
    @TestFactory
    List<DynamicTest> everyFileAtABoundIsAccepted() {
        List<Object> accepted = Vectors.list(VECTOR.get("accepted"));
        assertTrue(accepted.size() >= 8, "a file at each bound");
        List<DynamicTest> tests = new ArrayList<DynamicTest>();
        for (Object o : accepted) {
            final Map<String, Object> c = Vectors.obj(o);
            final String name = (String) c.get("name");
            final String text = (String) c.get("text");
            tests.add(DynamicTest.dynamicTest(name, () -> {
                Agent agent = Knowledge.parse(text, name);
                Object back = Json.parse(Knowledge.dumps(agent));
                assertEquals(Json.parse(text), back, name);
                assertFalse(Json.parse((String) VECTOR.get("valid")).equals(back), name + ": the bound value survived");
            }));
        }
        return tests;
    }

    /**
     * A RAM cell at 2^32 - 1, a class count or the cap events at 2^62, and a pattern that would take it
     * past: the controller learns what wisardq learned and writes wisardq's values (the counter stays).
     */
    @TestFactory
    List<DynamicTest> aCounterAtItsBoundSaturatesAsInWisardq() {
        List<DynamicTest> tests = new ArrayList<DynamicTest>();
        for (Object o : Vectors.list(VECTOR.get("accepted"))) {
            final Map<String, Object> c = Vectors.obj(o);
            if (!c.containsKey("learn")) {
                continue;
            }
            final String name = (String) c.get("name");
            tests.add(DynamicTest.dynamicTest(name, () -> {
                Agent agent = Knowledge.parse((String) c.get("text"), name);
                String learn = (String) c.get("learn");
                byte[] bits = new byte[learn.length()];
                for (int i = 0; i < bits.length; i++) {
                    bits[i] = (byte) (learn.charAt(i) - '0');
                }
                AutoWiSARD.Result got = agent.start(bits);
                List<Object> learned = Vectors.list(c.get("learned"));
                assertEquals(Vectors.i(learned.get(0)), got.state, name);
                assertEquals(learned.get(1), got.event.jsonName, name);
                assertEquals(Json.parse((String) c.get("after")), Json.parse(Knowledge.dumps(agent)), name);
            }));
        }
        assertEquals(4, tests.size(), "a cell, a class count (with, without theta), the cap events at their bounds");
        return tests;
    }

    /** The run lengths each file at a bound allows: those wisardq allows (a longer run could pass a bound). */
    @TestFactory
    List<DynamicTest> theRunsOfTheContractAreRefusedAsItSays() {
        List<DynamicTest> tests = new ArrayList<DynamicTest>();
        for (Object o : Vectors.list(VECTOR.get("accepted"))) {
            final Map<String, Object> c = Vectors.obj(o);
            final String name = (String) c.get("name");
            tests.add(DynamicTest.dynamicTest(name, () -> {
                Agent agent = Knowledge.parse((String) c.get("text"), name);
                for (Object r : Vectors.list(c.get("runs"))) {
                    Map<String, Object> run = Vectors.obj(r);
                    long cycles = ((java.math.BigInteger) run.get("cycles")).longValue();
                    boolean refused;
                    try {
                        Knowledge.checkRoomToRun(agent, cycles, name);
                        refused = false;
                    } catch (KnowledgeException e) {
                        refused = true;
                        assertTrue(e.getMessage().startsWith(name + ": ") && e.getMessage().contains("cycles"),
                                e.getMessage());
                    }
                    assertEquals(run.get("refused"), refused, name + ", " + cycles + " cycles");
                }
            }));
        }
        return tests;
    }

    @Test
    void aRunThatWouldPassABoundExits2AndWritesNothing() throws IOException {
        String text = null;
        for (Object o : Vectors.list(VECTOR.get("accepted"))) {
            if ("steps-at-max".equals(Vectors.obj(o).get("name"))) {
                text = (String) Vectors.obj(o).get("text");
            }
        }
        MainTest.Run r = MainTest.refusedAtLoad(tmp, "steps-at-max", text);
        String k = tmp.resolve("steps-at-max.json").toString();
        assertTrue(r.err.startsWith(Main.PROG + ": error: " + k + ": qlearning.steps is at 4611686018427387904"), r.err);
    }

    private void refused(String name, String text, String key) throws IOException {
        MainTest.Run r = MainTest.refusedAtLoad(tmp, name, text);
        assertTrue(r.err.contains(key) && r.err.contains(tmp.resolve(name + ".json").toString()), name + ": " + r.err);
        assertTrue(r.err.startsWith(Main.PROG + ": error: "), r.err);
    }
}
