// Open a viewer.html in headless Chromium (driven by playwright-core) and print what it saw as JSON.
// Usage: node browse_viewer.js PLAYWRIGHT_CORE_DIR CHROMIUM PAGE.html SCREENSHOT.png PROFILE_DIR
// Every request that is not the page's own file is refused and reported (the page must work
// offline); console errors and page errors are reported; the page's window.viewerState is read
// while it plays, after a pause, and after the scrub bar is moved.
"use strict";
const { chromium } = require(process.argv[2]);
const [chromiumPath, pagePath, shotPath, profile] = process.argv.slice(3);
const url = require("url").pathToFileURL(pagePath).href;

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

async function pixels(page) {
  // The WebGL canvas (drawn with preserveDrawingBuffer) copied into a 2D canvas: how many
  // pixels differ from the background colour, and how many distinct colours there are.
  return page.evaluate(() => {
    const src = document.querySelector("#view canvas");
    const c = document.createElement("canvas");
    c.width = src.width; c.height = src.height;
    const g = c.getContext("2d");
    g.drawImage(src, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    const bg = [0xf4, 0xf4, 0xf2];
    let differ = 0;
    const colours = new Set();
    for (let i = 0; i < d.length; i += 4) {
      if (Math.abs(d[i] - bg[0]) + Math.abs(d[i + 1] - bg[1]) + Math.abs(d[i + 2] - bg[2]) > 24) differ++;
      colours.add((d[i] >> 3) << 10 | (d[i + 1] >> 3) << 5 | (d[i + 2] >> 3));
    }
    return { width: c.width, height: c.height, differ, colours: colours.size };
  });
}

(async () => {
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: chromiumPath,
    headless: true,
    viewport: { width: 1000, height: 560 },
    args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
           "--disable-background-networking", "--disable-component-update", "--disable-sync",
           "--use-angle=swiftshader", "--enable-unsafe-swiftshader"],
  });
  const report = { refused: [], console_errors: [], page_errors: [], ms: {} };
  const t0 = Date.now(), mark = (what) => { report.ms[what] = Date.now() - t0; };
  mark("launched");
  await context.route("**/*", (route) => {
    const u = route.request().url();
    if (u === url) return route.continue();
    report.refused.push(u);
    return route.abort();
  });
  const page = context.pages()[0] || (await context.newPage());
  page.on("console", (m) => { if (m.type() === "error") report.console_errors.push(m.text()); });
  page.on("pageerror", (e) => report.page_errors.push(String(e)));
  try {
    await page.goto(url, { waitUntil: "load", timeout: 120000 });
    await page.waitForFunction(() => window.viewerState && (window.viewerState.ready ||
                               window.viewerState.error), null, { timeout: 120000 });
    mark("ready");
    const state = () => page.evaluate(() => ({ ...window.viewerState }));
    const first = await state();
    await sleep(600);
    const playing = await state();
    report.pixels = await pixels(page);
    await page.screenshot({ path: shotPath });
    mark("screenshot");
    await page.click("#play");
    const paused = await state();
    await sleep(300);
    const pausedLater = await state();
    await page.$eval("#scrub", (el) => { el.value = "0.5"; el.dispatchEvent(new Event("input")); });
    await sleep(200);
    const scrubbed = await state();
    await page.selectOption("#speed", "0.25");
    report.speed = (await state()).speed;
    report.states = { first, playing, paused, pausedLater, scrubbed };
    report.defect_buttons = await page.$$eval("#defects button", (b) => b.length);
    report.part_swatches = await page.$$eval("#parts .swatch", (s) => s.length);
    mark("done");
  } catch (e) {
    report.failure = String(e);
  }
  await context.close();
  process.stdout.write(JSON.stringify(report));
})();
