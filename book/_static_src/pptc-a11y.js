/* pptc-a11y.js: what the ipywidgets views (8.1, rendered in the static page by the HTML manager) leave out for
   readers of assistive technology, added once each widget has rendered (issue 15; the browser check's axe audit,
   tools/check_site.py, fails on both):
   - a slider's handle (noUiSlider's role="slider" element) has no accessible name: the widget's visible
     description (its <label class="widget-label">) is not tied to it. The handle gets aria-label = that text.
   - a widget box or HTML output that scrolls (a what-if label longer than its fixed height) cannot be reached
     with the keyboard: it gets tabindex="0", as the theme does for scrolling <pre> blocks. */
(function () {
  "use strict";
  function nameSliders(root) {
    root.querySelectorAll(".widget-slider, .widget-hslider, .widget-vslider").forEach(function (w) {
      var label = w.querySelector(":scope > label.widget-label");
      var text = label ? label.textContent.trim() : "";
      if (!text) return;
      w.querySelectorAll('[role="slider"]').forEach(function (h) {
        if (!h.getAttribute("aria-label") && !h.getAttribute("aria-labelledby")) h.setAttribute("aria-label", text);
      });
    });
  }
  function focusScrollers(root) {
    root.querySelectorAll(".jupyter-widgets.widget-box, .jupyter-widgets.widget-html, .widget-html-content").forEach(function (el) {
      var c = getComputedStyle(el);
      var scrolls = /(auto|scroll)/.test(c.overflowX + " " + c.overflowY) &&
        (el.scrollWidth > el.clientWidth || el.scrollHeight > el.clientHeight);
      if (scrolls && !el.hasAttribute("tabindex")) el.setAttribute("tabindex", "0");
      else if (!scrolls && el.getAttribute("tabindex") === "0" && el.dataset.pptcFocus === "1") el.removeAttribute("tabindex");
      if (scrolls) el.dataset.pptcFocus = "1";
    });
  }
  var pending = null;
  function mend() {
    pending = null;
    nameSliders(document);
    focusScrollers(document);
  }
  function soon() { if (pending === null) pending = setTimeout(mend, 50); }
  function start() {
    if (!document.querySelector(".cell_output, .jupyter-widgets")) return;
    new MutationObserver(soon).observe(document.body, {subtree: true, childList: true, attributes: true,
                                                       attributeFilter: ["class", "style"]});
    window.addEventListener("resize", soon);
    mend();
  }
  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", start);
  else start();
})();
