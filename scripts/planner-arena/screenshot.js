// Planner Arena's performance page for an exported database, every planner selected.
// node shot.js URL ATTRIBUTE OUT.png
const { chromium } = require('playwright-core');
(async () => {
  const [url, attribute, out] = process.argv.slice(2);
  const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: ['--no-sandbox'] });
  const page = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
  await page.goto(url);
  await page.waitForSelector('select#performance-attribute');
  await page.click('.alert .btn-close');
  await page.selectOption('select#performance-attribute', attribute);
  for (const box of await page.$$('input[name="performance-planners"]')) {
    if (!(await box.isChecked())) await box.check();
  }
  await page.waitForTimeout(6000);
  await page.screenshot({ path: out, fullPage: true });
  await browser.close();
})();
