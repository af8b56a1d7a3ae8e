package org.wisardq.brick;

import java.math.BigDecimal;
import java.math.BigInteger;
import java.util.ArrayList;
import java.util.Collections;
import java.util.LinkedHashMap;
import java.util.List;
import java.util.Map;

/**
 * A small strict JSON (RFC 8259) reader and writer, enough for knowledge files and the sim protocol.
 *
 * <p>Parsed values: {@code Map<String, Object>} (insertion order), {@code List<Object>},
 * {@code String}, {@code Boolean}, {@link #NULL}, {@code BigInteger} for numbers written without
 * fraction or exponent and {@code Double} for the others (as Python's json does: "1" is an int,
 * "1.0" a float). NaN, Infinity, duplicate keys, trailing text and nesting deeper than
 * {@link #MAX_DEPTH} are refused with a {@link JsonException} giving the position.
 */
public final class Json {
    /** JSON null (distinct from a missing key, which Map.get reports as Java null). */
    public static final Object NULL = new Object() {
        @Override
        public String toString() {
            return "null";
        }
    };
    public static final int MAX_DEPTH = 64;

    /** A text that is not valid JSON. */
    public static final class JsonException extends Exception {
        private static final long serialVersionUID = 1L;

        JsonException(String message) {
            super(message);
        }
    }

    private final String s;
    private int i;

    private Json(String s) {
        this.s = s;
    }

    public static Object parse(String text) throws JsonException {
        Json p = new Json(text);
        p.ws();
        Object v = p.value(0);
        p.ws();
        if (p.i != p.s.length()) {
            throw p.err("unexpected text after the JSON value");
        }
        return v;
    }

    private JsonException err(String what) {
        int line = 1, col = 1;
        for (int k = 0; k < i && k < s.length(); k++) {
            if (s.charAt(k) == '\n') {
                line++;
                col = 1;
            } else {
                col++;
            }
        }
        return new JsonException(what + " at line " + line + " column " + col);
    }

    private void ws() {
        while (i < s.length()) {
            char c = s.charAt(i);
            if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
                i++;
            } else {
                break;
            }
        }
    }

    private Object value(int depth) throws JsonException {
        if (depth >= MAX_DEPTH) {
            throw err("nested deeper than " + MAX_DEPTH + " levels");
        }
        if (i >= s.length()) {
            throw err("unexpected end of text");
        }
        char c = s.charAt(i);
        switch (c) {
            case '{':
                return object(depth);
            case '[':
                return array(depth);
            case '"':
                return string();
            case 't':
                return literal("true", Boolean.TRUE);
            case 'f':
                return literal("false", Boolean.FALSE);
            case 'n':
                return literal("null", NULL);
            default:
                if (c == '-' || (c >= '0' && c <= '9')) {
                    return number();
                }
                if (s.startsWith("NaN", i) || s.startsWith("Infinity", i)) {
                    throw err((c == 'N' ? "NaN" : "Infinity") + " is not a number JSON allows");
                }
                throw err("unexpected character " + quote(String.valueOf(c)));
        }
    }

    private Object literal(String word, Object v) throws JsonException {
        if (!s.startsWith(word, i)) {
            throw err("unexpected text, expected " + word);
        }
        i += word.length();
        return v;
    }

    private Map<String, Object> object(int depth) throws JsonException {
        i++; // {
        Map<String, Object> m = new LinkedHashMap<String, Object>();
        ws();
        if (i < s.length() && s.charAt(i) == '}') {
            i++;
            return m;
        }
        while (true) {
            ws();
            if (i >= s.length() || s.charAt(i) != '"') {
                throw err("expected a string key");
            }
            int at = i;
            String k = string();
            ws();
            if (i >= s.length() || s.charAt(i) != ':') {
                throw err("expected ':' after a key");
            }
            i++;
            ws();
            Object v = value(depth + 1);
            if (m.containsKey(k)) {
                i = at;
                throw err("duplicate key " + quote(k));
            }
            m.put(k, v);
            ws();
            if (i >= s.length()) {
                throw err("unexpected end of text in an object");
            }
            char c = s.charAt(i++);
            if (c == '}') {
                return m;
            }
            if (c != ',') {
                i--;
                throw err("expected ',' or '}' in an object");
            }
        }
    }

    private List<Object> array(int depth) throws JsonException {
        i++; // [
        List<Object> a = new ArrayList<Object>();
        ws();
        if (i < s.length() && s.charAt(i) == ']') {
            i++;
            return a;
        }
        while (true) {
            ws();
            a.add(value(depth + 1));
            ws();
            if (i >= s.length()) {
                throw err("unexpected end of text in a list");
            }
            char c = s.charAt(i++);
            if (c == ']') {
                return a;
            }
            if (c != ',') {
                i--;
                throw err("expected ',' or ']' in a list");
            }
        }
    }

    private String string() throws JsonException {
        i++; // opening quote
        StringBuilder sb = new StringBuilder();
        while (true) {
            if (i >= s.length()) {
                throw err("unterminated string");
            }
            char c = s.charAt(i++);
            if (c == '"') {
                return sb.toString();
            }
            if (c < 0x20) {
                i--;
                throw err("control character in a string");
            }
            if (c != '\\') {
                sb.append(c);
                continue;
            }
            if (i >= s.length()) {
                throw err("unterminated string");
            }
            char e = s.charAt(i++);
            switch (e) {
                case '"': sb.append('"'); break;
                case '\\': sb.append('\\'); break;
                case '/': sb.append('/'); break;
                case 'b': sb.append('\b'); break;
                case 'f': sb.append('\f'); break;
                case 'n': sb.append('\n'); break;
                case 'r': sb.append('\r'); break;
                case 't': sb.append('\t'); break;
                case 'u':
                    if (i + 4 > s.length()) {
                        throw err("short \\u escape");
                    }
                    int code = 0;
                    for (int k = 0; k < 4; k++) {
                        int d = Character.digit(s.charAt(i + k), 16);
                        if (d < 0) {
                            throw err("bad \\u escape");
                        }
                        code = code * 16 + d;
                    }
                    i += 4;
                    sb.append((char) code);
                    break;
                default:
                    i--;
                    throw err("bad escape \\" + e);
            }
        }
    }

    private Object number() throws JsonException {
        int start = i;
        if (s.charAt(i) == '-') {
            i++;
        }
        if (i >= s.length()) {
            throw err("bad number");
        }
        if (s.charAt(i) == '0') {
            i++;
        } else if (s.charAt(i) >= '1' && s.charAt(i) <= '9') {
            while (i < s.length() && Character.isDigit(s.charAt(i)) && s.charAt(i) < 128) {
                i++;
            }
        } else {
            if (s.startsWith("Infinity", i)) {
                throw err("-Infinity is not a number JSON allows");
            }
            throw err("bad number");
        }
        boolean real = false;
        if (i < s.length() && s.charAt(i) == '.') {
            real = true;
            i++;
            int d = digits();
            if (d == 0) {
                throw err("bad number: digits expected after '.'");
            }
        }
        if (i < s.length() && (s.charAt(i) == 'e' || s.charAt(i) == 'E')) {
            real = true;
            i++;
            if (i < s.length() && (s.charAt(i) == '+' || s.charAt(i) == '-')) {
                i++;
            }
            if (digits() == 0) {
                throw err("bad number: digits expected in the exponent");
            }
        }
        String t = s.substring(start, i);
        if (!real) {
            if (t.length() > 400) {
                throw err("integer too long");
            }
            return new BigInteger(t);
        }
        return Double.valueOf(Double.parseDouble(t)); // may be +-Infinity for 1e999: callers check finiteness
    }

    private int digits() {
        int n = 0;
        while (i < s.length() && s.charAt(i) >= '0' && s.charAt(i) <= '9') {
            i++;
            n++;
        }
        return n;
    }

    // -- writing --------------------------------------------------------------------------------

    /** One line, Python's default separators: {"a": 1, "b": [1, 2]}. */
    public static String write(Object v) {
        StringBuilder sb = new StringBuilder();
        emit(sb, v, -1, 0, false);
        return sb.toString();
    }

    /** Like Python's json.dumps(v, indent=1, sort_keys=True). */
    public static String writePretty(Object v) {
        StringBuilder sb = new StringBuilder();
        emit(sb, v, 1, 0, true);
        return sb.toString();
    }

    private static void newline(StringBuilder sb, int indent, int level) {
        sb.append('\n');
        for (int k = 0; k < indent * level; k++) {
            sb.append(' ');
        }
    }

    private static void emit(StringBuilder sb, Object v, int indent, int level, boolean sort) {
        if (v == null || v == NULL) {
            sb.append("null");
        } else if (v instanceof Boolean) {
            sb.append(((Boolean) v) ? "true" : "false");
        } else if (v instanceof String) {
            sb.append(quote((String) v));
        } else if (v instanceof Double || v instanceof Float) {
            sb.append(number(((Number) v).doubleValue()));
        } else if (v instanceof Integer || v instanceof Long || v instanceof BigInteger || v instanceof Short || v instanceof Byte) {
            sb.append(v.toString());
        } else if (v instanceof Map) {
            @SuppressWarnings("unchecked")
            Map<String, Object> m = (Map<String, Object>) v;
            if (m.isEmpty()) {
                sb.append("{}");
                return;
            }
            List<String> keys = new ArrayList<String>(m.keySet());
            if (sort) {
                Collections.sort(keys);
            }
            sb.append('{');
            boolean first = true;
            for (String k : keys) {
                if (!first) {
                    sb.append(indent >= 0 ? "," : ", ");
                }
                first = false;
                if (indent >= 0) {
                    newline(sb, indent, level + 1);
                }
                sb.append(quote(k)).append(": ");
                emit(sb, m.get(k), indent, level + 1, sort);
            }
            if (indent >= 0) {
                newline(sb, indent, level);
            }
            sb.append('}');
        } else if (v instanceof List) {
            List<?> a = (List<?>) v;
            if (a.isEmpty()) {
                sb.append("[]");
                return;
            }
            sb.append('[');
            boolean first = true;
            for (Object e : a) {
                if (!first) {
                    sb.append(indent >= 0 ? "," : ", ");
                }
                first = false;
                if (indent >= 0) {
                    newline(sb, indent, level + 1);
                }
                emit(sb, e, indent, level + 1, sort);
            }
            if (indent >= 0) {
                newline(sb, indent, level);
            }
            sb.append(']');
        } else {
            throw new IllegalArgumentException("cannot write a " + v.getClass().getName() + " as JSON");
        }
    }

    /** A double as JSON text that parses back to the same double; NaN and infinities are refused. */
    public static String number(double d) {
        if (Double.isNaN(d) || Double.isInfinite(d)) {
            throw new IllegalArgumentException(d + " is not a number JSON allows");
        }
        String t = Double.toString(d);
        if (Double.doubleToRawLongBits(Double.parseDouble(t)) != Double.doubleToRawLongBits(d)) {
            t = new BigDecimal(d).toString(); // exact decimal expansion: always reads back as d
            if (t.indexOf('.') < 0 && t.indexOf('E') < 0) {
                t = t + ".0";
            }
        }
        return t;
    }

    /** A string as a JSON string literal (null as the word null). */
    public static String quote(String v) {
        if (v == null) {
            return "null";
        }
        StringBuilder sb = new StringBuilder(v.length() + 2).append('"');
        for (int k = 0; k < v.length(); k++) {
            char c = v.charAt(k);
            switch (c) {
                case '"': sb.append("\\\""); break;
                case '\\': sb.append("\\\\"); break;
                case '\n': sb.append("\\n"); break;
                case '\r': sb.append("\\r"); break;
                case '\t': sb.append("\\t"); break;
                default:
                    if (c < 0x20 || c > 0x7e) {
                        sb.append(String.format("\\u%04x", (int) c));
                    } else {
                        sb.append(c);
                    }
            }
        }
        return sb.append('"').toString();
    }

    /** A short description of a parsed value for error messages. */
    public static String describe(Object v) {
        if (v == null) {
            return "nothing";
        }
        String t;
        if (v instanceof Map) {
            t = "an object";
        } else if (v instanceof List) {
            t = "a list of " + ((List<?>) v).size() + " items";
        } else {
            t = v instanceof String ? quote((String) v) : String.valueOf(v);
        }
        return t.length() > 60 ? t.substring(0, 57) + "..." : t;
    }
}
