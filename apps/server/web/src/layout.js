// The panel's layout: collapsible sections (<details class="section">) kept within the window, and
// the panel itself shown beside the view or, on a narrow screen, as a drawer over it.
//
// "Within the window": after the page starts, after a resize and whenever a section is opened, the
// least recently opened other sections are closed until the panel needs no scrolling (or only the
// one just opened is left). Section headers are always visible; the sections' own contents (a long
// curve list) may still scroll.

const NARROW = '(max-width: 900px)';

export function initLayout({ onResize = () => {} } = {}) {
  const panel = document.getElementById('panel');
  const toggle = document.getElementById('panel-toggle');
  const sections = () => Array.from(panel.querySelectorAll('details.section'));
  // least recently opened first; at the start, the bottom sections are the first to give way,
  // and the curves (the page's main work) the last
  let recent = sections().reverse();
  const curves = recent.find((s) => s.id === 'curves-section');
  if (curves) recent = [...recent.filter((s) => s !== curves), curves];

  const overflows = () => panel.scrollHeight > panel.clientHeight + 1;
  function fit(keep = null) {
    if (panel.clientHeight === 0) return;  // the drawer is closed
    for (const s of recent.slice()) {
      if (!overflows()) break;
      if (s === keep || !s.open) continue;
      if (sections().filter((x) => x.open).length <= 1) break;
      s.open = false;
    }
  }

  const watch = (s) => s.addEventListener('toggle', () => {
    if (!s.open) return;
    recent = [...recent.filter((x) => x !== s && x.isConnected), s];
    fit(s);
  });
  sections().forEach(watch);

  function setOpen(open) {
    document.body.classList.toggle('panel-closed', !open);
    toggle.setAttribute('aria-expanded', String(open));
    onResize();
    if (open) fit();
  }
  toggle.addEventListener('click', () => setOpen(document.body.classList.contains('panel-closed')));
  setOpen(!window.matchMedia(NARROW).matches);
  window.addEventListener('resize', () => fit());
  // A section whose contents grow later (a status line, the curve list, a preview) may push the
  // panel past the window: fit again then.
  const grown = new ResizeObserver(() => fit(recent[recent.length - 1]));
  sections().forEach((s) => grown.observe(s));

  // Sections added later (by other modules) take part too.
  const adopt = (s) => {
    if (recent.includes(s)) return;
    recent.unshift(s);
    watch(s);
    grown.observe(s);
  };
  return { fit, setOpen, adopt };
}
