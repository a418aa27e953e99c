// Connects Lichtblick (served locally, in headless Chromium) to a live Foxglove WebSocket server
// the way a user does: the app URL with ?ds=foxglove-websocket&ds.url=..., then Layouts ->
// "Import from file..." with the shipped layout; writes OUT/ready (the run may start before or
// after: the viewer retries the connection until it is up), waits until sim time moves, then screenshots
// the panels a few times while the run goes on. Prints ONE JSON line (panel titles, the
// viewer's clock at each shot and every 500 ms between shots, alerts, console errors, shots).
// Usage: node live.mjs --app URL --ws ws://127.0.0.1:PORT --layout-url URL --layout-name NAME
//          --out DIR [--shots 3] [--every-ms 4000] [--chromium /usr/bin/chromium]
// Runs from the viewer driver's folder ($USV_VIEWER_CACHE), which holds playwright-core and the
// driver's common.mjs (the file-dialog stand-in used for the layout import).
import fs from "node:fs";
import path from "node:path";
import { chromium } from "playwright-core";
import { pickerInitScript } from "./common.mjs";

const args = {};
for (let i = 2; i < process.argv.length; i++) {
  if (process.argv[i].startsWith("--")) args[process.argv[i].slice(2)] = process.argv[++i];
}
const OUT = args.out;
fs.mkdirSync(OUT, { recursive: true });
const SHOTS = Number(args.shots ?? 3);
const EVERY = Number(args["every-ms"] ?? 4000);
const consoleErrors = [];
const pageErrors = [];
const shots = [];
const summary = { ws: args.ws };
const browser = await chromium.launch({
  executablePath: args.chromium ?? "/usr/bin/chromium",
  args: ["--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist", "--no-sandbox"],
});
try {
  const page = await (await browser.newContext({ viewport: { width: 1600, height: 1000 } })).newPage();
  await page.addInitScript(pickerInitScript);
  page.on("console", (m) => { if (m.type() === "error") consoleErrors.push(m.text().slice(0, 400)); });
  page.on("pageerror", (e) => pageErrors.push(String(e.message).slice(0, 400)));
  const panels = async () => page.evaluate(() =>
    [...document.querySelectorAll("[data-testid^='panel-mouseenter-container ']")].map((e) => ({
      id: e.getAttribute("data-testid").replace("panel-mouseenter-container ", ""),
      title: e.innerText.split("\n")[0],
    })));
  const url = `${args.app}?ds=foxglove-websocket&ds.url=${encodeURIComponent(args.ws)}`;
  await page.goto(url);
  await page.getByTestId("layouts-left").waitFor({ timeout: 60000 });
  await page.waitForTimeout(3000);
  await page.getByTestId("layouts-left").click();
  await page.waitForTimeout(800);
  await page.evaluate((it) => window.__lbPickQueue.push(it), [{ url: args["layout-url"], name: args["layout-name"] }]);
  const importItem = page.getByTestId("import-layout");
  if ((await importItem.count()) > 0) await importItem.click();
  else await page.getByRole("button", { name: "Import layout" }).click();
  await page.waitForTimeout(4000);
  summary.panels = await panels();
  // Ready: loaded, layout imported (the viewer retries the connection until the run is up).
  fs.writeFileSync(path.join(OUT, "ready"), "");
  const clockNow = () => page.evaluate(() =>
    (document.body.innerText.match(/\d{4}-\d\d-\d\d \d+:\d\d:\d\d\.\d+ [AP]M [A-Z]+/) ?? [null])[0]);
  const t0 = Date.now();
  let first = await clockNow();
  while (Date.now() - t0 < Number(args["connect-timeout-ms"] ?? 180000)) {
    const now = await clockNow();
    if (now && first && now !== first) break; // connected, and sim time is moving
    first = first ?? now;
    await page.waitForTimeout(500);
  }
  summary.connectedAfterMs = Date.now() - t0;
  // The clock is read every 500 ms between shots too: a shot of a live 3D panel can take 30 s
  // on 2 cores (software WebGL), and the clock readings show the run going on meanwhile.
  summary.clocks = [];
  for (let k = 0; k < SHOTS; k++) {
    for (let waited = 0; waited < EVERY; waited += 500) {
      await page.waitForTimeout(500);
      summary.clocks.push(await clockNow().catch(() => null));
    }
    await page.mouse.move(2, 995);
    // Page screenshots clipped to the panel: an element screenshot waits for the element to be
    // "stable", which a live 3D panel never is. On a busy machine a frame can take long: a shot
    // that times out is recorded as such and the next one is tried.
    const t = Date.now();
    const clock = await clockNow().catch(() => null);
    const full = path.join(OUT, `live_${k}_full.png`);
    const scene = path.join(OUT, `live_${k}_3D.png`);
    try {
      await page.screenshot({ path: full, timeout: 30000 });
      const id = summary.panels.find((p) => p.id.startsWith("3D!"))?.id;
      const box = id ? await page.getByTestId(`panel-mouseenter-container ${id}`).boundingBox() : null;
      if (box) await page.screenshot({ path: scene, clip: box, timeout: 30000 });
      shots.push({ full, scene: box ? scene : null, clock, tookMs: Date.now() - t });
    } catch (e) {
      shots.push({ clock, error: String(e.message).split("\n")[0], tookMs: Date.now() - t });
    }
  }
  summary.alerts = await page.getByTestId("alerts-left").click().then(() => page.waitForTimeout(800))
    .then(() => page.getByTestId("sidebar-left").innerText()).catch(() => "");
  summary.topicsText = (await page.getByTestId("topics-left").click().then(() => page.waitForTimeout(800))
    .then(() => page.getByTestId("sidebar-left").innerText()).catch(() => "")).slice(0, 4000);
} catch (e) {
  summary.failure = String(e.message).split("\n").slice(0, 3).join(" | ");
}
await browser.close();
summary.shots = shots;
summary.consoleErrors = consoleErrors;
summary.pageErrors = pageErrors;
fs.writeFileSync(path.join(OUT, "live_summary.json"), JSON.stringify(summary, null, 2));
process.stdout.write(JSON.stringify(summary) + "\n");
