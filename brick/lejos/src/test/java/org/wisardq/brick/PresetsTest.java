package org.wisardq.brick;

import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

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

    @Test
    void unknownPresetNamesTheKnownOnes() {
        IllegalArgumentException e = assertThrows(IllegalArgumentException.class, () -> Presets.get("paper-nxt", 0));
        assertTrue(e.getMessage().contains("paper-ev3") && e.getMessage().contains("paper-nxt"), e.getMessage());
    }
}
