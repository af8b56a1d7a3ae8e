package org.wisardq.brick;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.math.BigInteger;
import java.util.Map;

import org.junit.jupiter.api.Test;

/**
 * The Java presets are wisardq's: the conformance vectors agent-paper-sim and agent-paper-ev3-readings
 * are generated from preset("paper-sim") and preset("paper-ev3"). If wisardq recalibrates a preset,
 * this fails until Presets.java is updated (otherwise the brick would silently learn differently).
 */
class PresetsTest {
    private static void same(String preset, String vector) {
        Replay r = new Replay(vector);
        AgentConfig mine = Presets.get(preset, r.config.seed());
        Object expected = r.vector.get("config");
        String d = Vectors.difference(expected, Vectors.roundTrip(Knowledge.agentConfigJson(mine)), preset);
        assertTrue(d == null, "Presets.java " + preset + " differs from wisardq's preset (conformance/" + vector
                + " config) at " + d + ": update Presets.java");
    }

    @Test
    void paperEv3IsWisardqs() {
        same(Presets.PAPER_EV3, "agent-paper-ev3-readings.json");
    }

    @Test
    void paperSimIsWisardqs() {
        same(Presets.PAPER_SIM, "agent-paper-sim.json");
    }

    /** agent-nav-ev3-readings is preset("nav-ev3") with epsilon_cycles shortened to 150 (conformance/generate.py). */
    @Test
    void navEv3IsWisardqs() {
        Replay r = new Replay("agent-nav-ev3-readings.json");
        Map<String, Object> expected = Vectors.obj(Vectors.roundTrip(r.vector.get("config")));
        assertEquals(BigInteger.valueOf(150), Vectors.obj(expected.get("qlearning")).get("epsilon_cycles"));
        Vectors.obj(expected.get("qlearning")).put("epsilon_cycles", BigInteger.valueOf(10000));
        AgentConfig mine = Presets.get(Presets.NAV_EV3, r.config.seed());
        String d = Vectors.difference(Vectors.roundTrip(expected), Vectors.roundTrip(Knowledge.agentConfigJson(mine)), "nav-ev3");
        assertTrue(d == null, "Presets.java nav-ev3 differs from wisardq's preset at " + d + ": update Presets.java");
        assertTrue(mine.qlearning.scheduled() && !Presets.get(Presets.PAPER_EV3, 1).qlearning.scheduled());
    }

    @Test
    void unknownPresetNamesTheKnownOnes() {
        IllegalArgumentException e = assertThrows(IllegalArgumentException.class, () -> Presets.get("paper-nxt", 0));
        assertTrue(e.getMessage().contains("paper-ev3") && e.getMessage().contains("paper-nxt"), e.getMessage());
    }
}
