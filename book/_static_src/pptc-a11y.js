/* pptc-a11y.js: what the ipywidgets views (8.1, rendered in the static page by the HTML manager) leave out for
   readers of assistive technology, added once each widget has rendered (issue 15; the browser check's axe audit,
   tools/check_site.py, fails on both):
   - a slider's handle (noUiSlider's role="slider" element) has no accessible name: the widget's visible
     description (its <label class="widget-label">) is not tied to it. The handle gets aria-label = that text.
   - a widget box or HTML output that scrolls (a what-if label longer than its fixed height) cannot be reached
     with the keyboard: it gets tabindex="0", as the theme does for scrolling <pre> blocks.
   - an ipywidgets Image has no alt (and a tooltip breaks its view in the HTML manager 1.0.15): a what-if
     position's image gets the text of its label (pptc.present.widgets: a VBox of the label, class
     pptc-whatif-label, and the image), which names the values it was run with and its verdict; the live
     what-if's image gets its status line (class pptc-live-status).
   - a text box or drop-down without a visible description (the live what-if's per-state cells) is named only
     by its tooltip, a title that screen readers need not read: the title becomes its aria-label. */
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
  function text(el) { return el ? el.textContent.replace(/\s+/g, " ").trim() : ""; }
  function altImages(root) {
    root.querySelectorAll(".jupyter-widgets img:not([alt])").forEach(function (img) {
      var box = img.parentElement, label = box ? box.querySelector(":scope > .pptc-whatif-label") : null;
      if (label && text(label)) { img.setAttribute("alt", "Plot of the run with " + text(label)); return; }
      var live = img.closest(".pptc-live-whatif");
      if (live) {
        var status = text(live.querySelector(".pptc-live-status"));
        img.setAttribute("alt", "Plot over time of the output, the states and their constraints, and the input of " +
                         "the run the controls above set, as it was when the book was built" + (status ? ": " + status : ""));
      }
    });
  }
  function nameFields(root) {
    root.querySelectorAll(".jupyter-widgets input, .jupyter-widgets select, .jupyter-widgets textarea").forEach(function (f) {
      if (f.getAttribute("aria-label") || f.getAttribute("aria-labelledby")) return;
      var label = f.id ? document.querySelector('label[for="' + CSS.escape(f.id) + '"]') : null;
      if (label && text(label) && label.offsetParent !== null) return;  // a visible description names it
      var title = f.getAttribute("title") || (label ? label.getAttribute("title") : "") ||
                  (f.closest(".jupyter-widgets") || f).getAttribute("title") || "";
      if (title && title !== "null") f.setAttribute("aria-label", title);
    });
  }
  var pending = null;
  function mend() {
    pending = null;
    nameSliders(document);
    focusScrollers(document);
    altImages(document);
    nameFields(document);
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
