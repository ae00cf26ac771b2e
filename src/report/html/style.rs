//! The report's inline CSS: screen and print (A4, page numbers, the audit
//! record on a page of its own).

pub(super) const CSS: &str = r#"
:root { --ink: #202020; --muted: #555; --rule: #c4c4c4; --v1: #1f5fa8; --v2: #c86a10; --warn: #c0392b; --ok: #2e7d32; }
* { box-sizing: border-box; }
html { font-family: "DejaVu Sans", "Liberation Sans", "Helvetica Neue", Arial, sans-serif; font-size: 15px; color: var(--ink); background: #fff; }
body { max-width: 1010px; margin: 0 auto; padding: 24px 28px 48px; line-height: 1.45; }
header { border-bottom: 3px solid var(--ink); padding-bottom: .6rem; }
h1 { font-size: 1.65rem; margin: 0 0 .25rem; }
h2 { font-size: 1.3rem; border-bottom: 1px solid var(--ink); padding-bottom: .15rem; margin: 2.2rem 0 .6rem; break-after: avoid; page-break-after: avoid; }
h3 { font-size: 1.05rem; margin: 1.3rem 0 .4rem; break-after: avoid; page-break-after: avoid; }
p { margin: .4rem 0; }
.meta { color: var(--muted); font-size: .9rem; margin: .15rem 0; }
table { border-collapse: collapse; width: 100%; margin: .4rem 0 1rem; font-size: .9rem; }
th, td { border: 1px solid var(--rule); padding: .22rem .45rem; text-align: left; vertical-align: top; }
th { background: #efefef; font-weight: 600; }
thead { display: table-header-group; }
tr { break-inside: avoid; page-break-inside: avoid; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td.flag { color: var(--warn); font-weight: 600; }
table.results td:last-child { white-space: pre-line; }
figure { margin: 1rem 0 1.4rem; break-inside: avoid; page-break-inside: avoid; }
figcaption { font-size: .86rem; color: var(--muted); margin-top: .35rem; }
svg { display: block; max-width: 100%; height: auto; border: 1px solid #e2e2e2; }
.status { border: 2px solid var(--ok); padding: .55rem .8rem; margin: .9rem 0; }
.status.bad { border-color: var(--warn); background: #fdf0ee; }
.status strong { letter-spacing: .03em; }
.absent { border-left: 4px solid var(--rule); padding: .3rem .75rem; color: var(--muted); margin: .6rem 0; }
.error { border-left: 4px solid var(--warn); padding: .3rem .75rem; color: var(--warn); }
ul.warnings li { margin: .15rem 0; }
code, pre, .mono { font-family: "DejaVu Sans Mono", "Liberation Mono", "Courier New", monospace; }
code { font-size: .88em; }
pre.source { white-space: pre-wrap; overflow-wrap: anywhere; font-size: .78rem; line-height: 1.35; border: 1px solid var(--rule); padding: .6rem .7rem; background: #fafafa; }
.hash { font-family: "DejaVu Sans Mono", "Liberation Mono", monospace; overflow-wrap: anywhere; }
nav.toc ol { columns: 2; margin: .3rem 0; padding-left: 1.4rem; }
nav.toc a { color: inherit; }
@page { size: A4; margin: 14mm 12mm 16mm;
  @bottom-left { content: "precrash report"; font-size: 8pt; color: #555; }
  @bottom-right { content: counter(page) " / " counter(pages); font-size: 8pt; color: #555; } }
@media print {
  html { font-size: 10pt; }
  body { max-width: none; padding: 0; }
  * { -webkit-print-color-adjust: exact; print-color-adjust: exact; }
  a { color: inherit; text-decoration: none; }
  .status.bad, pre.source { background: none; }
  h2 { break-before: auto; }
  section.audit { break-before: page; page-break-before: always; }
}
"#;
