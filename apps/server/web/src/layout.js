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

  // A section's opening is noted when it is first seen open, not only in its 'toggle' event: that
  // event comes a task later, and a ResizeObserver fit that runs in between would otherwise take
  // the section just opened for the least recently opened one and close it again.
  const seenOpen = new Set(sections().filter((s) => s.open));
  function noteOpenings() {
    for (const s of sections()) {
      if (!s.open) seenOpen.delete(s);
      else if (!seenOpen.has(s)) {
        seenOpen.add(s);
        recent = [...recent.filter((x) => x !== s && x.isConnected), s];
      }
    }
  }

  const overflows = () => panel.scrollHeight > panel.clientHeight + 1;
  // Closes the least recently opened sections until the panel fits; the most recent stays open.
  function fit() {
    if (panel.clientHeight === 0) return;  // the drawer is closed
    noteOpenings();
    const keep = recent[recent.length - 1];
    for (const s of recent.slice()) {
      if (!overflows()) break;
      if (s === keep || !s.open) continue;
      if (sections().filter((x) => x.open).length <= 1) break;
      s.open = false;
      seenOpen.delete(s);
    }
  }

  const watch = (s) => s.addEventListener('toggle', () => {
    if (s.open) fit();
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
  const grown = new ResizeObserver(() => fit());
  sections().forEach((s) => grown.observe(s));

  // Sections added later (by other modules) take part too.
  const adopt = (s) => {
    if (recent.includes(s)) return;
    recent.unshift(s);
    if (s.open) seenOpen.add(s);  // open from the start: not an opening to keep over the others
    watch(s);
    grown.observe(s);
  };
  return { fit, setOpen, adopt };
}
