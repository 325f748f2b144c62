// CI: checks the math of lieflow's API docs, as `cargo docs` built them into DOC_DIR.
//
//   node .ci/katex/check.mjs target/doc
//
// 1. docs/katex-header.html loads the KaTeX of this package's lock file: the version in its URLs
//    and its subresource-integrity hashes are those of node_modules/katex/dist.
// 2. Every page of the workspace's crates carries the header.
// 3. Every formula renders: ```math blocks (display) and $…$ / $$…$$ in text (inline), each
//    through katex.renderToString with throwOnError. A `$` left unpaired within a text node means
//    that Markdown broke the formula (an emphasis or a tag inside it), and fails too.
import { createHash } from "node:crypto";
import { readFileSync, readdirSync, statSync } from "node:fs";
import { dirname, join, relative } from "node:path";
import { fileURLToPath } from "node:url";
import katex from "katex";

const here = dirname(fileURLToPath(import.meta.url));
const root = join(here, "..", "..");
const docDir = process.argv[2];
if (!docDir) {
  console.error("usage: node .ci/katex/check.mjs DOC_DIR");
  process.exit(2);
}

const failures = [];

// 1. The header pins the KaTeX installed here, byte for byte.
const header = readFileSync(join(root, "docs", "katex-header.html"), "utf8");
const dist = join(here, "node_modules", "katex", "dist");
const pinned = [...header.matchAll(/katex@([0-9.]+)\/dist\/([^"]+)"\s+integrity="([^"]+)"/g)];
if (pinned.length !== 3) {
  failures.push(`docs/katex-header.html: expected 3 pinned KaTeX files, found ${pinned.length}`);
}
for (const [, version, file, integrity] of pinned) {
  if (version !== katex.version) {
    failures.push(`docs/katex-header.html loads KaTeX ${version}, the lock file has ${katex.version}`);
  }
  const digest = "sha384-" + createHash("sha384").update(readFileSync(join(dist, file))).digest("base64");
  if (digest !== integrity) {
    failures.push(`docs/katex-header.html: integrity of ${file} is ${integrity}, the file's is ${digest}`);
  }
}

// 2.–3. The pages of the workspace's own crates.
const crates = readdirSync(docDir).filter(
  (name) => (name === "lieflow" || name.startsWith("lieflow_")) && statSync(join(docDir, name)).isDirectory(),
);
if (crates.length === 0) {
  failures.push(`${docDir}: no lieflow crate documented (run \`cargo docs\` first)`);
}

function* pages(dir) {
  for (const entry of readdirSync(dir, { withFileTypes: true })) {
    const path = join(dir, entry.name);
    if (entry.isDirectory()) yield* pages(path);
    else if (entry.name.endsWith(".html")) yield path;
  }
}

const decode = (html) =>
  html
    .replace(/&lt;/g, "<")
    .replace(/&gt;/g, ">")
    .replace(/&quot;/g, '"')
    .replace(/&#39;/g, "'")
    .replace(/&#x27;/g, "'")
    .replace(/&amp;/g, "&");

function render(tex, displayMode, where) {
  try {
    katex.renderToString(tex, { displayMode, throwOnError: true, strict: "error" });
    return 1;
  } catch (error) {
    failures.push(`${where}: ${displayMode ? "display" : "inline"} math ${JSON.stringify(tex)}: ${error.message}`);
    return 0;
  }
}

let pageCount = 0;
let formulas = 0;
for (const crate of crates) {
  for (const page of pages(join(docDir, crate))) {
    const html = readFileSync(page, "utf8");
    const where = relative(docDir, page);
    // Redirect stubs (<meta http-equiv="refresh">) have no content of their own.
    if (!html.includes('name="rustdoc-vars"')) continue;
    pageCount += 1;
    if (!html.includes("katex.min.js")) {
      failures.push(`${where}: the KaTeX header is missing (build the docs with \`cargo docs\`)`);
    }
    const body = html.slice(html.indexOf("<body"));
    for (const [, tex] of body.matchAll(/<pre class="language-math"><code>([\s\S]*?)<\/code><\/pre>/g)) {
      formulas += render(decode(tex), true, where);
    }
    // Text outside code, scripts and styles, one text node at a time, as auto-render sees it.
    const prose = body.replace(/<(pre|code|script|style|textarea)\b[\s\S]*?<\/\1>/g, "<x>");
    for (const node of prose.split(/<[^>]*>/)) {
      if (!node.includes("$")) continue;
      const text = decode(node);
      const rest = text.replace(/\$\$([\s\S]+?)\$\$|\$([^$]+?)\$/g, (_, display, inline) => {
        formulas += render(display ?? inline, display !== undefined, where);
        return "";
      });
      if (rest.includes("$")) {
        failures.push(`${where}: an unpaired $ in ${JSON.stringify(text.trim().slice(0, 120))}`);
      }
    }
  }
}

if (failures.length > 0) {
  console.error(failures.join("\n"));
  console.error(`${failures.length} problem(s) in the docs' math`);
  process.exit(1);
}
console.log(`KaTeX ${katex.version}: ${formulas} formulas on ${pageCount} pages of ${crates.length} crates render`);
