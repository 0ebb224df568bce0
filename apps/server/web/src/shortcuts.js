// The page's keyboard shortcuts, wherever the focus is (a slider, a menu, a button, the canvas),
// except in text fields, where keys are text. They are read on the document in the capture phase,
// so a focused control never swallows them (a menu's type-ahead would take N as "next option
// starting with n"), and `?` shows them all (Esc closes). See docs/web.md.

const $ = (id) => document.getElementById(id);

// [keys, what they do] for the overlay; the mouse's part too, since that is where one looks.
export const SHORTCUTS = [
  ['Click', 'add a vertex at the end of the selected curve'],
  ['Shift+click on the curve', 'insert a vertex there, between its neighbours'],
  ['Drag a vertex', 'move it'],
  ['Alt (held)', 'no snapping to curve ends and feature lines'],
  ['Delete / Backspace', 'delete the selected vertex'],
  ['Shift+Delete', 'delete the selected curve'],
  ['N', 'new curve'],
  ['C', 'close or open the selected curve'],
  ['H', 'hide or show the selected curve'],
  ['F2 / double-click in the list', 'rename the selected curve'],
  ['F', 'fit the view to the cloud'],
  ['Ctrl+Z', 'undo'],
  ['Ctrl+Shift+Z / Ctrl+Y', 'redo'],
  ['Esc', 'deselect the vertex, close this help'],
  ['?', 'show this help'],
];

const TEXT_TYPES = new Set(['text', 'number', 'search', 'email', 'password', 'url', 'tel']);

// Keys typed here are text, not shortcuts.
export function isTextField(el) {
  if (!el || !(el instanceof Element)) return false;
  if (el.isContentEditable || el instanceof HTMLTextAreaElement) return true;
  return el instanceof HTMLInputElement && TEXT_TYPES.has((el.type || 'text').toLowerCase());
}

function fillHelp() {
  const tbody = $('help-keys');
  if (!tbody || tbody.childElementCount) return;
  for (const [keys, what] of SHORTCUTS) {
    const tr = document.createElement('tr');
    const k = document.createElement('td');
    k.textContent = keys;
    const w = document.createElement('td');
    w.textContent = what;
    tr.append(k, w);
    tbody.append(tr);
  }
}

export function showHelp(show = true) {
  fillHelp();
  $('help').hidden = !show;
}

export function helpShown() {
  return !$('help').hidden;
}

// actions: {undo, redo, deleteVertex, deleteCurve, newCurve, toggleClosed, toggleHidden, rename,
// fit, escape}. Ctrl or Cmd (macOS) for the undo keys.
export function installShortcuts(actions) {
  fillHelp();
  $('help-close').addEventListener('click', () => showHelp(false));
  $('help').addEventListener('click', (e) => {
    if (e.target === $('help')) showHelp(false);
  });
  document.addEventListener('keydown', (e) => {
    if (isTextField(e.target)) return;
    const key = e.key;
    const mod = e.ctrlKey || e.metaKey;
    let action = null;
    if (mod && !e.altKey && (key === 'z' || key === 'Z')) action = e.shiftKey ? actions.redo : actions.undo;
    else if (mod && !e.altKey && (key === 'y' || key === 'Y')) action = actions.redo;
    else if (mod || e.altKey) return;  // the browser's own (Ctrl+R, Alt+Left...)
    else if (key === '?') action = () => showHelp(!helpShown());
    else if (key === 'Escape') action = helpShown() ? () => showHelp(false) : actions.escape;
    else if (helpShown()) return;
    else if (key === 'Delete' || key === 'Backspace') action = e.shiftKey ? actions.deleteCurve : actions.deleteVertex;
    else if (key === 'n' || key === 'N') action = actions.newCurve;
    else if (key === 'c' || key === 'C') action = actions.toggleClosed;
    else if (key === 'h' || key === 'H') action = actions.toggleHidden;
    else if (key === 'F2') action = actions.rename;
    else if (key === 'f' || key === 'F') action = actions.fit;
    if (!action) return;
    e.preventDefault();
    e.stopPropagation();
    action();
  }, true);
}
