package org.wisardq.brick;

import java.io.BufferedReader;
import java.io.IOException;
import java.io.InputStreamReader;
import java.io.OutputStream;
import java.math.BigInteger;
import java.net.InetSocketAddress;
import java.net.Socket;
import java.net.SocketTimeoutException;
import java.nio.charset.StandardCharsets;
import java.util.LinkedHashMap;
import java.util.Map;

/**
 * A robot served by {@code wisardq serve} over TCP, one JSON object per line each way:
 *
 * <pre>
 * {"op": "sense"}               -> {"ok": true, "reading": {"distance_cm": 12.5, "touch_left": false, "touch_right": true}}
 * {"op": "act", "action": 0}    -> {"ok": true, "hit": false, "moved_m": 0.03}
 * {"op": "reset", "seed": S}   -> {"ok": true}     (--sim-reset: the served robot restarts as for seed S)
 * {"op": "close"}               -> {"ok": true}
 * {"op": "hello", "token": T}  -> {"ok": true}     (--token: sent first, before anything else)
 * any failure                   -> {"ok": false, "error": "..."}
 * </pre>
 *
 * <p>With a token, the hello is the connection's first request (a server started with a token
 * answers anything else, or a wrong token, with an error and hangs up); a server without a token
 * accepts any hello. A refused hello is a {@link TokenRefused}. The token never appears in a
 * message.
 *
 * A distance of null reads as "no echo" (NaN, which Table 4 encodes as far). Every problem (refused
 * connection, timeout, a reply that is not the expected JSON, an error reply) is an IOException
 * whose message says what was sent and what came back.
 */
public final class SimRobot implements Robot {
    public static final int DEFAULT_TIMEOUT_MS = 30000;
    private static final int MAX_LINE = 1 << 20;

    private final Socket socket;
    private final BufferedReader in;
    private final OutputStream out;
    private final String where;
    private boolean closed;

    /** The server answered the hello with {"ok": false}: a wrong or missing token (bad input, exit 2). */
    public static final class TokenRefused extends IOException {
        private static final long serialVersionUID = 1L;

        TokenRefused(String message) {
            super(message);
        }
    }

    public SimRobot(String host, int port, int timeoutMs) throws IOException {
        this(host, port, timeoutMs, null);
    }

    /**
     * Connects; with a non-null {@code token}, sends {"op": "hello", "token": token} first and
     * requires {"ok": true} ({@link TokenRefused} when the server says no, the socket closed).
     */
    public SimRobot(String host, int port, int timeoutMs, String token) throws IOException {
        this.where = host + ":" + port;
        Socket s = new Socket();
        try {
            s.connect(new InetSocketAddress(host, port), timeoutMs);
            s.setSoTimeout(timeoutMs);
            s.setTcpNoDelay(true);
        } catch (IOException e) {
            s.close();
            throw new IOException("cannot connect to the robot server at " + where + " (" + e.getMessage() + ")", e);
        }
        this.socket = s;
        this.in = new BufferedReader(new InputStreamReader(s.getInputStream(), StandardCharsets.UTF_8));
        this.out = s.getOutputStream();
        if (token != null) {
            hello(token);
        }
    }

    private void hello(String token) throws IOException {
        Map<String, Object> req = new LinkedHashMap<String, Object>();
        req.put("op", "hello");
        req.put("token", token);
        try {
            call(req, "{\"op\": \"hello\", \"token\": ...}");
        } catch (Refused e) {
            closed = true;
            socket.close(); // the server hangs up after a refused hello
            throw new TokenRefused("--sim " + where + ": the server refused the token ("
                    + e.reason.replace('\r', ' ').replace('\n', ' ') + ")");
        } catch (IOException e) {
            closed = true;
            socket.close();
            throw e;
        }
    }

    /** An {"ok": false} reply. */
    private static final class Refused extends IOException {
        private static final long serialVersionUID = 1L;
        final String reason;

        Refused(String message, String reason) {
            super(message);
            this.reason = reason;
        }
    }

    /** "HOST:PORT" (IPv6 as [::1]:PORT) to host and port; IllegalArgumentException otherwise. */
    public static Object[] parseAddress(String text) {
        int colon = text.lastIndexOf(':');
        if (colon <= 0 || colon == text.length() - 1) {
            throw new IllegalArgumentException("--sim expects HOST:PORT, got " + Json.quote(text));
        }
        String host = text.substring(0, colon);
        if (host.startsWith("[") && host.endsWith("]")) {
            host = host.substring(1, host.length() - 1);
        }
        int port;
        try {
            port = Integer.parseInt(text.substring(colon + 1));
        } catch (NumberFormatException e) {
            throw new IllegalArgumentException("--sim expects HOST:PORT with a port number, got " + Json.quote(text));
        }
        if (port < 1 || port > 65535) {
            throw new IllegalArgumentException("--sim port must be in [1, 65535], got " + port);
        }
        return new Object[] {host, port};
    }

    private Map<String, Object> call(Map<String, Object> request) throws IOException {
        return call(request, null);
    }

    /** One request and its reply; {@code shown} (if not null) stands for the request in messages. */
    private Map<String, Object> call(Map<String, Object> request, String shown) throws IOException {
        if (closed) {
            throw new IOException("the connection to " + where + " is closed");
        }
        String sent = Json.write(request);
        String line = shown == null ? sent : shown;
        out.write((sent + "\n").getBytes(StandardCharsets.UTF_8));
        out.flush();
        String reply;
        try {
            reply = readLine();
        } catch (SocketTimeoutException e) {
            throw new IOException("no reply from " + where + " to " + line + " within " + socket.getSoTimeout() + " ms");
        }
        if (reply == null) {
            throw new IOException("the robot server at " + where + " closed the connection (request " + line + ")");
        }
        Object v;
        try {
            v = Json.parse(reply);
        } catch (Json.JsonException e) {
            throw new IOException("the reply of " + where + " to " + line + " is not JSON (" + e.getMessage() + "): " + clip(reply));
        }
        if (!(v instanceof Map)) {
            throw new IOException("the reply of " + where + " to " + line + " is not a JSON object: " + clip(reply));
        }
        @SuppressWarnings("unchecked")
        Map<String, Object> m = (Map<String, Object>) v;
        Object ok = m.get("ok");
        if (Boolean.FALSE.equals(ok)) {
            Object err = m.get("error");
            String reason = err instanceof String ? (String) err : clip(reply);
            throw new Refused("the robot server refused " + line + ": " + reason, reason);
        }
        if (!Boolean.TRUE.equals(ok)) {
            throw new IOException("the reply of " + where + " to " + line + " has no \"ok\": true/false: " + clip(reply));
        }
        return m;
    }

    private String readLine() throws IOException {
        StringBuilder sb = new StringBuilder();
        while (true) {
            int c = in.read();
            if (c < 0) {
                return sb.length() == 0 ? null : sb.toString();
            }
            if (c == '\n') {
                return sb.toString();
            }
            if (sb.length() >= MAX_LINE) {
                throw new IOException("a reply line from " + where + " is longer than " + MAX_LINE + " characters");
            }
            sb.append((char) c);
        }
    }

    private static String clip(String s) {
        return s.length() > 200 ? s.substring(0, 197) + "..." : s;
    }

    private static double number(Object v, String key, String reply) throws IOException {
        if (v instanceof Double && !((Double) v).isNaN() && !((Double) v).isInfinite()) {
            return (Double) v;
        }
        if (v instanceof BigInteger) {
            return ((BigInteger) v).doubleValue();
        }
        throw new IOException("the robot server's " + key + " must be a finite number, got " + Json.describe(v) + " in " + reply);
    }

    private static boolean bool(Object v, String key, String reply) throws IOException {
        if (v instanceof Boolean) {
            return (Boolean) v;
        }
        throw new IOException("the robot server's " + key + " must be true or false, got " + Json.describe(v) + " in " + reply);
    }

    @Override
    public EV3Reading sense() throws IOException {
        Map<String, Object> req = new LinkedHashMap<String, Object>();
        req.put("op", "sense");
        Map<String, Object> m = call(req);
        Object r = m.get("reading");
        String shown = Json.write(m);
        if (!(r instanceof Map)) {
            throw new IOException("the robot server's sense reply has no \"reading\" object: " + clip(shown));
        }
        @SuppressWarnings("unchecked")
        Map<String, Object> reading = (Map<String, Object>) r;
        if (reading.containsKey("ranges") && !reading.containsKey("distance_cm")) {
            throw new IOException("the robot served at " + where + " is a sonar13 robot; this controller drives an ev3 "
                    + "(start the server with: wisardq serve --robot ev3)");
        }
        Object d = reading.get("distance_cm");
        double distance = d == Json.NULL ? Double.NaN : number(d, "reading.distance_cm", clip(shown));
        return new EV3Reading(distance, bool(reading.get("touch_left"), "reading.touch_left", clip(shown)),
                bool(reading.get("touch_right"), "reading.touch_right", clip(shown)));
    }

    @Override
    public Outcome act(int action) throws IOException {
        Map<String, Object> req = new LinkedHashMap<String, Object>();
        req.put("op", "act");
        req.put("action", action);
        Map<String, Object> m = call(req);
        String shown = clip(Json.write(m));
        boolean hit = bool(m.get("hit"), "hit", shown);
        Object moved = m.get("moved_m");
        double movedM = moved == null ? 0.0 : moved == Json.NULL ? Double.NaN : number(moved, "moved_m", shown);
        return new Outcome(hit, movedM);
    }

    /** {"op": "reset", "seed": S}: a fresh served robot, placed as wisardq run places it with this seed. */
    public void reset(long seed) throws IOException {
        Map<String, Object> req = new LinkedHashMap<String, Object>();
        req.put("op", "reset");
        req.put("seed", Knowledge.unsigned(seed));
        call(req);
    }

    @Override
    public boolean stopRequested() {
        return false;
    }

    /** Says close to the server (best effort) and closes the socket. */
    @Override
    public void close() throws IOException {
        if (closed) {
            return;
        }
        try {
            Map<String, Object> req = new LinkedHashMap<String, Object>();
            req.put("op", "close");
            call(req);
        } catch (IOException e) {
            // the server may be gone already; the socket is closed below either way
        } finally {
            closed = true;
            socket.close();
        }
    }
}
