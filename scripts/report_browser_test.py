"""Opens a runner report in headless Chromium (Debian's /usr/bin/chromium, driven by
Playwright) and checks what a reader relies on: the page loads with no console error
and no script error, every figure the folder holds is in the page and decoded, and
clicking a column's header sorts the table by it (numbers as numbers), then the other
way. Saves a screenshot of the top of the page.

    python scripts/report_browser_test.py REPORT.html RESULTS_DIR SCREENSHOT.png
"""

import os
import sys

from playwright.sync_api import sync_playwright

CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


def column(page, table, index):
    """The sort keys of one column of a table, top to bottom."""
    return page.eval_on_selector_all(
        f"#{table} tbody tr",
        f"rows => rows.map(r => r.children[{index}].dataset.v ?? r.children[{index}].textContent)",
    )


def header_index(page, table, name):
    names = page.eval_on_selector_all(f"#{table} thead th", "hs => hs.map(h => h.textContent)")
    assert name in names, f"{table} has no column {name}: {names}"
    return names.index(name)


def main(report, results, screenshot):
    errors = []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=os.environ.get("CHROMIUM", "/usr/bin/chromium"), args=CHROMIUM_ARGS)
        page = browser.new_page(viewport={"width": 1280, "height": 900})
        page.on("console", lambda m: errors.append(f"console {m.type}: {m.text}") if m.type == "error" else None)
        page.on("pageerror", lambda e: errors.append(f"page error: {e}"))
        # Anything the page asks of the network is a failure: it must be self-contained.
        requests = []
        page.on("request", lambda r: requests.append(r.url) if not r.url.startswith(("file:", "data:")) else None)
        page.goto("file://" + os.path.abspath(report))
        page.wait_for_load_state("load")

        figures = sorted(f for f in os.listdir(results) if f.endswith((".png", ".gif")) and not f.startswith("."))
        alts = page.eval_on_selector_all("img", "is => is.map(i => i.alt)")
        assert sorted(alts) == figures, f"figures in the page {alts}, in the folder {figures}"
        broken = page.eval_on_selector_all("img", "is => is.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.alt)")
        assert not broken, f"images that did not load: {broken}"

        # The screenshot: the top of the page, its headline table sorted by success.
        if page.query_selector("#pooled"):
            page.click(f"#pooled thead th:nth-child({header_index(page, 'pooled', 'success') + 1})")
        page.evaluate("window.scrollTo(0, 0)")
        page.screenshot(path=screenshot)

        # Sorting: a text column, then a number column both ways.
        table = "comparison" if page.query_selector("#comparison") else "summary"
        name = header_index(page, table, "planner")
        page.click(f"#{table} thead th:nth-child({name + 1})")
        text = column(page, table, name)
        assert text == sorted(text, key=lambda s: s.lower()) or text == sorted(text), f"planner column not sorted: {text[:8]}"
        number = header_index(page, table, "count")
        page.click(f"#{table} thead th:nth-child({number + 1})")
        up = [float(v) for v in column(page, table, number)]
        assert up == sorted(up), f"count not ascending: {up[:8]}"
        page.click(f"#{table} thead th:nth-child({number + 1})")
        down = [float(v) for v in column(page, table, number)]
        assert down == sorted(down, reverse=True), f"count not descending: {down[:8]}"
        # Numbers sort as numbers, not as text ("10" after "9"): on a column whose text
        # order differs from its number order, or the check could not fail.
        name = "mean_replans" if table == "comparison" else "replans_mean"
        replans = header_index(page, table, name)
        page.click(f"#{table} thead th:nth-child({replans + 1})")
        values = [float(v) for v in column(page, table, replans)]
        as_text = sorted(column(page, table, replans))
        assert [float(v) for v in as_text] != sorted(values), f"{name}: text order equals number order"
        assert values == sorted(values), f"{name} not sorted as numbers: {values[:8]}"

        # What a reader sees is the value it sorts by (cut to six decimals).
        shown = page.eval_on_selector_all(
            "table.sortable td[data-v]", "cs => cs.map(c => [c.dataset.v, c.textContent])"
        )
        for value, text in shown:
            try:
                v, t = float(value), float(text)
            except ValueError:
                continue
            assert abs(v - t) <= 1e-6 * max(1.0, abs(v)), f"a cell shows {text} for {value}"

        browser.close()
    assert not errors, "\n".join(errors)
    assert not requests, f"the page asked the network for {requests}"
    print(f"report ok: {len(figures)} figures loaded, tables sort, no console errors; screenshot {screenshot}")


if __name__ == "__main__":
    main(*sys.argv[1:4])
