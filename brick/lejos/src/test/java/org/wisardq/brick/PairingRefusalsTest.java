package org.wisardq.brick;

import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.IOException;
import java.nio.file.Path;
import java.util.HashMap;
import java.util.List;
import java.util.Map;

import org.junit.jupiter.api.DynamicTest;
import org.junit.jupiter.api.TestFactory;
import org.junit.jupiter.api.io.TempDir;

/**
 * Pairings beyond the paper's: every file of conformance/brick-pairing-refusals.json (wisardq writes and
 * loads them) is refused at load with exit code 2 and a message naming its key and what this brick runs,
 * and nothing is written (as the ev3dev controller does, tests/brick_ev3dev/test_pairing_refusals.py).
 */
class PairingRefusalsTest {
    @TempDir
    Path tmp;

    static final Map<String, Object> VECTOR = Vectors.load("brick-pairing-refusals.json");

    /** What the message says the brick runs instead, per key. */
    static final Map<String, String> RUNS = new HashMap<String, String>();

    static {
        RUNS.put("reward", "the reward table of Tables 2 and 5; learn it with wisardq run --reward table");
        RUNS.put("state_maker", "AutoWiSARD");
        RUNS.put("learner", "Q-learning");
    }

    @TestFactory
    List<DynamicTest> everyOtherPairingIsRefusedNamingItsKey() {
        assertTrue(Vectors.list(VECTOR.get("cases")).size() >= 5, "the intrinsic reward, two state makers, two learners");
        return Vectors.perRefusal(VECTOR.get("cases"), this::refused);
    }

    private void refused(String name, String text, String key) throws IOException, Json.JsonException {
        MainTest.Run r = MainTest.refusedAtLoad(tmp, name, text);
        Object value = Vectors.obj(Json.parse(text)).get(key);
        String said = tmp.resolve(name + ".json") + ": " + key + ": " + Json.quote((String) value)
                + " is not run on this brick (it runs ";
        // the clear refusal, not the generic unknown-key one
        assertTrue(r.err.startsWith(Main.PROG + ": error: " + said), r.err);
        assertTrue(r.err.contains(RUNS.get(key)) && !r.err.contains("unknown"), r.err);
    }
}
