// An independent ROS 2 CDR implementation (@foxglove/rosmsg2-serialization, with the .msg
// parser @foxglove/rosmsg) against proprio_ros2's bytes (tests/ros2/js_test.cpp,
// tests/ros2/node_test.cpp).
//
//   node check.mjs write OUT.json TYPES ROOT...
//     For each pkg/Type in TYPES (comma-separated): a message with a distinct value in every
//     field, generated from its definition, and foxglove's CDR bytes of it (hex, with the
//     4-byte encapsulation header). proprio decodes and re-encodes them.
//   node check.mjs read IN.json ROOT...
//     For each {type, hex, values} proprio wrote: foxglove decodes hex and must find values;
//     it encodes values and must write hex (up to rmw's padding to a multiple of 4 bytes).
//
// ROOT: a directory holding <pkg>/msg/<Type>.msg, or pkg=DIR for one package's msg directory.
import fs from "node:fs";
import path from "node:path";
import { parse } from "@foxglove/rosmsg";
import { MessageReader, MessageWriter } from "@foxglove/rosmsg2-serialization";

const PRIMITIVE = new Set(["bool", "byte", "char", "int8", "uint8", "int16", "uint16", "int32",
  "uint32", "int64", "uint64", "float32", "float64", "string", "wstring"]);

function find(roots, type) {
  const [pkg, name] = type.split("/");
  for (const root of roots) {
    const eq = root.indexOf("=");
    const file = eq > 0 ? (root.slice(0, eq) === pkg ? path.join(root.slice(eq + 1), `${name}.msg`) : null)
      : path.join(root, pkg, "msg", `${name}.msg`);
    if (file && fs.existsSync(file)) return fs.readFileSync(file, "utf8");
  }
  throw new Error(`no definition of ${type} under ${roots.join(", ")}`);
}

// The full definition text of `type`: its own, then each type it uses once, as ROS 2 tools
// (ros2 bag, foxglove) concatenate them.
function definitionText(roots, type) {
  const seen = new Set([type]);
  const parts = [find(roots, type)];
  const queue = [type];
  while (queue.length > 0) {
    const t = queue.shift();
    const pkg = t.split("/")[0];
    for (const raw of find(roots, t).split("\n")) {
      const line = raw.split("#")[0].trim();
      if (!line || /^\S+\s+[A-Z][A-Z0-9_]*\s*=/.test(line)) continue;
      let ft = line.split(/\s+/)[0].replace(/\[.*\]$/, "").replace(/<=\d+$/, "");
      if (PRIMITIVE.has(ft)) continue;
      if (!ft.includes("/")) ft = `${pkg}/${ft}`;
      if (seen.has(ft)) continue;
      seen.add(ft);
      queue.push(ft);
      parts.push(`${"=".repeat(80)}\nMSG: ${ft}\n${find(roots, ft)}`);
    }
  }
  return parts.join("\n");
}

function definitions(roots, type) {
  return parse(definitionText(roots, type), { ros2: true });
}

// A message whose every field has its own value (a counter), from the parsed definitions.
function generate(defs, name, counter) {
  const def = name === undefined ? defs[0] : defs.find((d) => d.name === name);
  if (!def) throw new Error(`no parsed definition of ${name}`);
  const msg = {};
  const one = (f) => {
    const k = ++counter.n;
    if (f.isComplex) return generate(defs, f.type, counter);
    switch (f.type) {
      case "bool": return k % 2 === 1;
      case "byte": case "char": case "uint8": return k % 251;
      case "int8": return (k % 120) - 60;
      case "int16": return -k * 7;
      case "uint16": return k * 7;
      case "int32": return -k * 1001;
      case "uint32": return k * 1001;
      case "int64": return BigInt(-k) * 1000000007n;
      case "uint64": return BigInt(k) * 1000000007n;
      case "float32": return Math.fround(k + 0.5);
      case "float64": return k + 0.25;
      case "string": return `s${k}`;
      case "time": case "duration": return { sec: k, nanosec: k * 1000 };
      default: throw new Error(`type ${f.type} is not generated`);
    }
  };
  for (const f of def.definitions) {
    if (f.isConstant) continue;
    if (f.isArray) {
      const n = f.arrayLength ?? (counter.n % 3) + 1;
      msg[f.name] = Array.from({ length: n }, () => one(f));
    } else {
      msg[f.name] = one(f);
    }
  }
  return msg;
}

const hex = (bytes) => Buffer.from(bytes).toString("hex");

// JSON keeps integers of 64 bits as strings (proprio writes them so); typed arrays as arrays.
function plain(v) {
  if (typeof v === "bigint") return v.toString();
  if (ArrayBuffer.isView(v)) return Array.from(v, plain);
  if (Array.isArray(v)) return v.map(plain);
  if (v && typeof v === "object") return Object.fromEntries(Object.entries(v).map(([k, x]) => [k, plain(x)]));
  return v;
}

function differences(a, b, where, out) {
  if (typeof a === "number" && typeof b === "number") {
    if (!(a === b || (Number.isNaN(a) && Number.isNaN(b)))) out.push(`${where}: ${a} != ${b}`);
  } else if (Array.isArray(a) && Array.isArray(b)) {
    if (a.length !== b.length) out.push(`${where}: length ${a.length} != ${b.length}`);
    else a.forEach((x, i) => differences(x, b[i], `${where}[${i}]`, out));
  } else if (a && b && typeof a === "object" && typeof b === "object") {
    for (const k of new Set([...Object.keys(a), ...Object.keys(b)])) differences(a[k], b[k], `${where}.${k}`, out);
  } else if (a !== b) {
    out.push(`${where}: ${JSON.stringify(a)} != ${JSON.stringify(b)}`);
  }
  return out;
}

// proprio's bytes may carry up to 3 more zero bytes than foxglove's: the payload is padded to a
// multiple of 4 (rmw_cyclonedds: serdata_rmw::resize; Cyclone: the same), and Cyclone says how
// many in the encapsulation options' low two bits (DDS-XTypes 1.3, 7.6.3.1.2), which readers
// ignore; rmw_cyclonedds leaves them 0. The representation (bytes 0-1) must be the same.
function sameContent(ours, theirs) {
  const pad = ours.length - theirs.length;
  if (pad < 0 || pad > 3 || ours.length < 4) return false;
  if (ours[0] !== theirs[0] || ours[1] !== theirs[1] || ours[2] !== 0) return false;
  if (ours[3] !== 0 && ours[3] !== pad) return false;
  for (let i = 4; i < ours.length; ++i) if (ours[i] !== (i < theirs.length ? theirs[i] : 0)) return false;
  return true;
}

// Values as proprio writes them (64-bit integers as strings) back to what the writer takes.
function typed(defs, name, v) {
  const def = name === undefined ? defs[0] : defs.find((d) => d.name === name);
  const out = {};
  for (const f of def.definitions) {
    if (f.isConstant) continue;
    const conv = (x) => (f.isComplex ? typed(defs, f.type, x)
      : f.type === "int64" || f.type === "uint64" ? BigInt(x) : x);
    out[f.name] = f.isArray ? v[f.name].map(conv) : conv(v[f.name]);
  }
  return out;
}

function main(argv) {
  const [mode, file, ...rest] = argv;
  if (mode === "write") {
    const [types, ...roots] = rest;
    const cases = types.split(",").map((type) => {
      const defs = definitions(roots, type);
      const values = generate(defs, undefined, { n: 0 });
      const bytes = new MessageWriter(defs).writeMessage(values);
      return { type, hex: hex(bytes), values: plain(values) };
    });
    fs.writeFileSync(file, JSON.stringify(cases, null, 1));
    console.log(`check.mjs: ${cases.length} types written by foxglove to ${file}`);
    return 0;
  }
  if (mode === "read") {
    const roots = rest;
    const cases = JSON.parse(fs.readFileSync(file, "utf8"));
    let bad = 0;
    for (const c of cases) {
      const defs = definitions(roots, c.type);
      const ours = Buffer.from(c.hex, "hex");
      const reader = new MessageReader(defs);
      const decoded = plain(reader.readMessage(ours));
      const diff = differences(decoded, c.values, c.type, []);
      const theirs = new MessageWriter(defs).writeMessage(typed(defs, undefined, c.values));
      const problems = [...diff.slice(0, 5)];
      if (!sameContent(ours, theirs))
        problems.push(`bytes differ: proprio ${ours.length} bytes ${c.hex.slice(0, 64)}..., foxglove ${theirs.length} bytes ${hex(theirs).slice(0, 64)}...`);
      if (problems.length > 0) {
        ++bad;
        console.log(`check.mjs: ${c.type}: ${problems.join("; ")}`);
      }
    }
    console.log(`check.mjs: ${cases.length - bad} of ${cases.length} messages agree with foxglove`);
    return bad === 0 && cases.length > 0 ? 0 : 1;
  }
  console.error("usage: check.mjs write OUT.json TYPES ROOT... | read IN.json ROOT...");
  return 2;
}

try {
  process.exitCode = main(process.argv.slice(2));
} catch (e) {
  console.error(`check.mjs: ${e.message}`);
  process.exitCode = 1;
}
