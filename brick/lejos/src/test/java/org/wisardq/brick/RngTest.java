package org.wisardq.brick;

import static org.junit.jupiter.api.Assertions.assertArrayEquals;
import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.util.ArrayList;
import java.util.List;
import java.util.Map;

import org.junit.jupiter.api.DynamicTest;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.TestFactory;

/** rng.json: SplitMix64 outputs, random(), below(k), permutation(30), final state, derive_seed. */
class RngTest {
    @TestFactory
    List<DynamicTest> everyCaseOfRngJson() {
        List<Object> cases = Vectors.list(Vectors.load("rng.json").get("cases"));
        assertTrue(cases.size() >= 5, "rng.json has " + cases.size() + " cases");
        List<DynamicTest> tests = new ArrayList<DynamicTest>();
        for (Object c : cases) {
            final Map<String, Object> cs = Vectors.obj(c);
            tests.add(DynamicTest.dynamicTest("seed " + cs.get("seed"), () -> replay(cs)));
        }
        return tests;
    }

    private static void replay(Map<String, Object> cs) {
        long seed = Vectors.u64(cs.get("seed"));
        SplitMix64 g = new SplitMix64(seed);
        int k = 0;
        for (Object v : Vectors.list(cs.get("next_u64"))) {
            assertEquals(v, SplitMix64.toHex(g.nextU64()), "next_u64[" + k++ + "]");
        }
        k = 0;
        for (Object v : Vectors.list(cs.get("then_random"))) {
            double got = g.random();
            assertEquals(Double.doubleToLongBits(Vectors.d(v)), Double.doubleToLongBits(got), "random[" + k++ + "] = " + got);
        }
        // then_below: in the order listed in the file (the parser keeps key order)
        for (Map.Entry<String, Object> e : Vectors.obj(cs.get("then_below")).entrySet()) {
            long bound = Long.parseLong(e.getKey());
            k = 0;
            for (Object v : Vectors.list(e.getValue())) {
                assertEquals(Vectors.u64(v), g.below(bound), "below(" + bound + ")[" + k++ + "]");
            }
        }
        List<Object> perm = Vectors.list(cs.get("then_permutation_30"));
        int[] want = new int[perm.size()];
        for (int i = 0; i < want.length; i++) {
            want[i] = Vectors.i(perm.get(i));
        }
        assertArrayEquals(want, g.permutation(30), "permutation(30)");
        assertEquals(cs.get("final_state"), SplitMix64.toHex(g.getState()), "final_state");
        for (Map.Entry<String, Object> e : Vectors.obj(cs.get("derive_seed")).entrySet()) {
            assertEquals(e.getValue(), SplitMix64.toHex(SplitMix64.deriveSeed(seed, Long.parseLong(e.getKey()))),
                    "derive_seed(" + Long.toUnsignedString(seed) + ", " + e.getKey() + ")");
        }
    }

    @Test
    void hexRoundTripAndRefusals() {
        assertEquals("0xffffffffffffffff", SplitMix64.toHex(-1L));
        assertEquals("0x0000000000000001", SplitMix64.toHex(1L));
        assertEquals(-1L, SplitMix64.fromHex("0xffffffffffffffff"));
        assertThrows(IllegalArgumentException.class, () -> SplitMix64.fromHex("0x123"));
        assertThrows(IllegalArgumentException.class, () -> SplitMix64.fromHex("0x+fffffffffffffff"));
        assertThrows(IllegalArgumentException.class, () -> SplitMix64.fromHex("1xffffffffffffffff"));
    }

    @Test
    void belowRefusesZeroAndHandlesPowersOfTwo() {
        SplitMix64 g = new SplitMix64(7);
        assertThrows(IllegalArgumentException.class, () -> g.below(0));
        SplitMix64 a = new SplitMix64(7), b = new SplitMix64(7);
        // a power of two never rejects: below(8) is the top 63 bits mod 8 of each draw
        for (int i = 0; i < 100; i++) {
            assertEquals((b.nextU64() >>> 1) % 8, a.below(8));
        }
        // the largest bound 2^63 - 1: the limit is 2^63 - 1, and results stay below the bound
        long r = a.below(Long.MAX_VALUE);
        assertTrue(r >= 0 && r < Long.MAX_VALUE);
    }
}
