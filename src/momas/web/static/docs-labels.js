// /docs: Swagger UI leaves the fields of an operation's "Try it out" form without an accessible
// name (the request body's textarea, the parameters' inputs). Each gets one as Swagger UI draws it:
// the parameter's name, or "Request body (JSON)".
const unnamed = 'textarea:not([aria-label]), input:not([aria-label]):not([type=hidden]), select:not([aria-label])';

function nameFields(root) {
  for (const field of root.querySelectorAll(unnamed)) {
    if (field.labels && field.labels.length) continue;
    const parameter = field.closest('tr[data-param-name]');
    if (parameter) field.setAttribute('aria-label', `${parameter.dataset.paramName} (${parameter.dataset.paramIn || 'parameter'})`);
    else if (field.classList.contains('body-param__text')) field.setAttribute('aria-label', 'Request body (JSON)');
    else if (field.placeholder) field.setAttribute('aria-label', field.placeholder);
  }
}

new MutationObserver(() => nameFields(document.body)).observe(document.body, { childList: true, subtree: true });
nameFields(document.body);
